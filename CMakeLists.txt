cmake_minimum_required(VERSION 3.22)
project(translucent_fpga LANGUAGES CXX VERSION 0.1.0)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

find_package(embree 3 REQUIRED)
# Debian 12's OpenImageIOConfig.cmake names /usr/include/opencv4 even when OpenCV is absent, which
# breaks configuration; the library itself needs no OpenCV, so it is found directly.
find_path(OIIO_INCLUDE_DIR OpenImageIO/imageio.h REQUIRED)
find_library(OIIO_LIBRARY OpenImageIO REQUIRED)
find_library(OIIO_UTIL_LIBRARY OpenImageIO_Util REQUIRED)
add_library(oiio INTERFACE)
target_include_directories(oiio INTERFACE ${OIIO_INCLUDE_DIR})
target_link_libraries(oiio INTERFACE ${OIIO_LIBRARY} ${OIIO_UTIL_LIBRARY})
find_package(glm REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Catch2 2 REQUIRED)
find_package(Threads REQUIRED)
# xsimd is header-only; Debian 12's xsimdConfig.cmake also links "xtl", a library that does not
# exist, so the header is found directly.
find_path(XSIMD_INCLUDE_DIR xsimd/xsimd.hpp REQUIRED)

add_compile_options(-Wall -Wextra)
# The instruction set: float mode's pass 2 runs on SIMD registers of the widest width it allows
# (hls/simd.h). The default, x86-64-v3 (AVX2 and FMA, 8 floats), runs on any x86 machine since
# about 2015; -DSSS_ARCH=native uses what the build machine has (AVX-512 here, 16 floats), for a
# binary that runs on machines like it. No product is fused into a sum, in any build: float mode
# keeps the bits of the IEEE operations its kernels are written in, whatever the instruction set.
# Math functions do not set errno (nothing reads it), so that a square root can be vectorised.
set(SSS_ARCH "x86-64-v3" CACHE STRING "the -march of the build (x86-64-v3: AVX2; native: the build machine's)")
add_compile_options(-march=${SSS_ARCH} -ffp-contract=off -fno-math-errno)
# The source tree, where the executable finds data/ and scripts/ when it runs from the build tree;
# an installed executable finds them relative to itself (host/support/install_paths.h).
add_compile_definitions(SSS_SOURCE_DIR="${CMAKE_SOURCE_DIR}" SSS_VERSION="${PROJECT_VERSION}")
# The commit the binary is built from, refreshed at every build (host/support/provenance.h).
add_custom_target(sss_build_info
                  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUTPUT=${CMAKE_BINARY_DIR}/generated/sss_build_info.h
                          -P ${CMAKE_SOURCE_DIR}/cmake/build_info.cmake
                  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/sss_build_info.h
                  COMMENT "Recording the source commit")

# HLS kernels and their support library: header-only templates (one source for every backend).
add_library(hls INTERFACE)
target_include_directories(hls INTERFACE ${CMAKE_SOURCE_DIR})
target_link_libraries(hls INTERFACE glm::glm)
target_include_directories(hls INTERFACE ${XSIMD_INCLUDE_DIR})

# The host, one library per layer (docs/architecture.md); each links only the layers below it, and
# cmake/check_layers.cmake fails the build when a file includes a header of a layer above its own.
set(HOST_LAYERS support scene physics accel flow render cli)
set(LAYER_BELOW "")
string(REPLACE ";" "," HOST_LAYER_LIST "${HOST_LAYERS}")  # a list argument of one word
foreach(layer IN LISTS HOST_LAYERS)
  file(GLOB LAYER_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/host/${layer}/*.cpp ${CMAKE_SOURCE_DIR}/host/${layer}/*.h)
  list(FILTER LAYER_SOURCES EXCLUDE REGEX "/main\\.cpp$")
  add_library(sss_${layer} STATIC ${LAYER_SOURCES})
  target_include_directories(sss_${layer} PUBLIC ${CMAKE_SOURCE_DIR})
  target_link_libraries(sss_${layer} PUBLIC hls ${LAYER_BELOW})
  add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/layers/${layer}.checked
                     COMMAND ${CMAKE_COMMAND} -DLAYER=${layer} -DLAYERS=${HOST_LAYER_LIST} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
                             -DSTAMP=${CMAKE_BINARY_DIR}/layers/${layer}.checked -P ${CMAKE_SOURCE_DIR}/cmake/check_layers.cmake
                     DEPENDS ${LAYER_SOURCES} ${CMAKE_SOURCE_DIR}/cmake/check_layers.cmake
                     COMMENT "Checking the includes of host/${layer}")
  add_custom_target(sss_${layer}_layer_check DEPENDS ${CMAKE_BINARY_DIR}/layers/${layer}.checked)
  add_dependencies(sss_${layer} sss_${layer}_layer_check)
  set(LAYER_BELOW sss_${layer})
endforeach()
target_link_libraries(sss_support PUBLIC oiio glm::glm nlohmann_json::nlohmann_json Threads::Threads)
target_include_directories(sss_support PRIVATE ${CMAKE_BINARY_DIR}/generated)
add_dependencies(sss_support sss_build_info)
target_link_libraries(sss_scene PUBLIC embree)
add_library(host INTERFACE)
target_link_libraries(host INTERFACE sss_cli)

add_executable(sss host/cli/main.cpp)
target_link_libraries(sss PRIVATE host)

# `cmake --install build --prefix P`: P/bin/sss and, in P/share/sss, what it reads at run time (the
# data, the flow's scripts, its benches and RTL modules, the headers those benches include). The
# executable finds them relative to itself, so the installed tree can be moved as a whole.
include(GNUInstallDirs)
set(SSS_INSTALL_SHARE ${CMAKE_INSTALL_DATADIR}/sss)
file(RELATIVE_PATH SSS_SHARE_FROM_BIN /${CMAKE_INSTALL_BINDIR} /${SSS_INSTALL_SHARE})
target_compile_definitions(sss_support PRIVATE SSS_SHARE_FROM_BIN="${SSS_SHARE_FROM_BIN}")
install(TARGETS sss RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY data scripts DESTINATION ${SSS_INSTALL_SHARE} PATTERN __pycache__ EXCLUDE)
install(DIRECTORY hls/rtl DESTINATION ${SSS_INSTALL_SHARE}/hls)
install(DIRECTORY testbench/cosim DESTINATION ${SSS_INSTALL_SHARE}/testbench)
install(FILES host/support/vector_set.h host/support/files.h host/support/errors.h DESTINATION ${SSS_INSTALL_SHARE}/host/support)
install(FILES LICENSE README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})

enable_testing()
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/testbench/csim/*.cpp)
add_executable(csim_tests ${TEST_SOURCES})
target_link_libraries(csim_tests PRIVATE host Catch2::Catch2)
target_compile_definitions(csim_tests PRIVATE SSS_BUNNY_PATH="${CMAKE_SOURCE_DIR}/../shared/models/bunny.ply")
include(Catch)
catch_discover_tests(csim_tests PROPERTIES LABELS unit)

# libFuzzer targets of the parsers that read untrusted bytes (testbench/fuzz; clang only: the
# preset "sanitize"; scripts/fuzz.sh runs them).
option(SSS_FUZZ "build the libFuzzer targets (needs clang)" OFF)
if(SSS_FUZZ)
  foreach(parser mesh scene profile vector_manifest)
    add_executable(fuzz_${parser} testbench/fuzz/fuzz_${parser}.cpp)
    target_link_libraries(fuzz_${parser} PRIVATE host)
    target_compile_options(fuzz_${parser} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${parser} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()

# The command line, end to end.
add_test(NAME cli_render COMMAND bash ${CMAKE_SOURCE_DIR}/testbench/cli/check_render.sh $<TARGET_FILE:sss>)
add_test(NAME cli_help COMMAND sss render --help)
# `cmake --install` gives a tree that still works after it is moved.
add_test(NAME install_relocatable COMMAND bash ${CMAKE_SOURCE_DIR}/testbench/cli/check_install.sh ${CMAKE_BINARY_DIR})
# The layer check refuses an include from a layer above.
add_test(NAME layers_refuse_upward_include COMMAND bash ${CMAKE_SOURCE_DIR}/testbench/flow/check_layers.sh ${CMAKE_SOURCE_DIR})
# The tracing front end refuses data-dependent control at compile time.
add_test(NAME trace_rejects_data_dependent_branch
         COMMAND bash ${CMAKE_SOURCE_DIR}/testbench/trace_errors/check.sh ${CMAKE_CXX_COMPILER} ${CMAKE_SOURCE_DIR})
# The HLS flow: XLS IR, Verilog, lint, Yosys and Verilator co-simulation of every kernel.
add_test(NAME hls_flow COMMAND bash ${CMAKE_SOURCE_DIR}/testbench/flow/check_hls.sh $<TARGET_FILE:sss>)
set_tests_properties(hls_flow PROPERTIES TIMEOUT 2400)  # 100,000 vectors a kernel and an ECP5 route of every unit: 20 minutes and more on a shared 2-core machine
# --trace, the field-by-field mismatch report and its automatic FST window (a corrupted vector set).
add_test(NAME cosim_mismatch_report COMMAND bash ${CMAKE_SOURCE_DIR}/testbench/flow/check_cosim_mismatch.sh $<TARGET_FILE:sss>)
# The AXI4-Stream wrapper co-simulated on a frame, and the FuseSoC core's lint and synthesis targets.
add_test(NAME axi_stream_wrapper COMMAND bash ${CMAKE_SOURCE_DIR}/testbench/flow/check_axi_stream.sh $<TARGET_FILE:sss>)
# The 4-state reset check catches a valid register left out of the reset (Icarus Verilog).
add_test(NAME four_state_reset_check COMMAND bash ${CMAKE_SOURCE_DIR}/testbench/flow/check_four_state.sh ${CMAKE_SOURCE_DIR})
# Products with a factor of at most 4 bits go to adders in the ECP5 synthesis, equal to the product.
add_test(NAME ecp5_thin_products COMMAND bash ${CMAKE_SOURCE_DIR}/testbench/flow/check_thin_products.sh ${CMAKE_SOURCE_DIR})
# The registers around each multiplier moved into the MULT18X18D, equal to synth_ecp5's netlist.
add_test(NAME ecp5_dsp_registers COMMAND bash ${CMAKE_SOURCE_DIR}/testbench/flow/check_dsp_registers.sh ${CMAKE_SOURCE_DIR})
# Several placements of one netlist, the fastest kept; a stopped route is no route.
add_test(NAME ecp5_route_seeds COMMAND bash ${CMAKE_SOURCE_DIR}/testbench/flow/check_route_seeds.sh ${CMAKE_SOURCE_DIR})
add_test(NAME rtl_render COMMAND bash ${CMAKE_SOURCE_DIR}/testbench/flow/check_rtl.sh $<TARGET_FILE:sss>)
set_tests_properties(rtl_render PROPERTIES TIMEOUT 1200)
# The whole top at one lane, placed and routed on the LFE5U-85F (a few minutes).
add_test(NAME route_top_small COMMAND bash ${CMAKE_SOURCE_DIR}/testbench/flow/check_route.sh $<TARGET_FILE:sss>)
set_tests_properties(route_top_small PROPERTIES TIMEOUT 1800)
add_test(NAME sweep_quick COMMAND bash ${CMAKE_SOURCE_DIR}/testbench/flow/check_sweep.sh $<TARGET_FILE:sss>)
# `sss bench --table1` at a small size: the paper's Table 1 rows and their counts.
add_test(NAME bench_table1 COMMAND bash ${CMAKE_SOURCE_DIR}/testbench/cli/check_table1.sh $<TARGET_FILE:sss>
                                  ${CMAKE_SOURCE_DIR}/../shared/models/bunny.ply)
set_tests_properties(bench_table1 PROPERTIES SKIP_RETURN_CODE 77)
# `sss accuracy` at a small size: the reference and the footprint against the slab's closed form.
add_test(NAME accuracy_small COMMAND bash ${CMAKE_SOURCE_DIR}/testbench/flow/check_accuracy.sh $<TARGET_FILE:sss>)
# `sss fit`: the fitted profile of the default scene and of the bunny meets its bound and is smaller
# than the generic one. The HLS results are cached in the build tree, by design hash, across runs.
add_test(NAME fit_default COMMAND bash ${CMAKE_SOURCE_DIR}/testbench/flow/check_fit.sh $<TARGET_FILE:sss> default 0.01
                                  ${CMAKE_BINARY_DIR}/fit_design_cache)
add_test(NAME fit_bunny COMMAND bash ${CMAKE_SOURCE_DIR}/testbench/flow/check_fit.sh $<TARGET_FILE:sss>
                                ${CMAKE_SOURCE_DIR}/data/scenes/bunny.json 0.1 ${CMAKE_BINARY_DIR}/fit_design_cache)
set_tests_properties(fit_default fit_bunny PROPERTIES TIMEOUT 1200 SKIP_RETURN_CODE 77)
# The sweep on Dask: a worker killed mid-task changes nothing in results.csv, a failing task is
# recorded once, an unreachable scheduler is refused (testbench/flow/check_dask.py).
add_test(NAME sweep_dask_faults COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/testbench/flow/check_dask.py $<TARGET_FILE:sss>
                                        ${CMAKE_BINARY_DIR}/sweep_dask_faults)
set_tests_properties(sweep_dask_faults PROPERTIES TIMEOUT 1200 LABELS flow)
# Kill -9 at seeded random points and resume: the same results as a run never interrupted, and
# damaged cache entries found by their SHA256SUMS and rebuilt (testbench/flow/check_resume.py).
foreach(command sweep fit hls)
  add_test(NAME kill_resume_${command} COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/testbench/flow/check_resume.py
                                               $<TARGET_FILE:sss> ${command} ${CMAKE_BINARY_DIR}/kill_resume/${command})
  set_tests_properties(kill_resume_${command} PROPERTIES TIMEOUT 1800 LABELS flow)
endforeach()

# The cache of tool runs (scripts/flow/tool_cache.py): a stand-in tool, run once for the same inputs.
add_test(NAME tool_cache COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/testbench/flow/check_tool_cache.py ${CMAKE_BINARY_DIR}/tool_cache_check)

# The flows share one cache of tool runs in the build tree (a bench, a synthesis, a route built
# once for the suite, and cold in a clean clone); hls_flow goes first and builds the default
# design's units, which the other flows of that design then take from the cache.
get_property(all_tests DIRECTORY PROPERTY TESTS)
set_tests_properties(${all_tests} PROPERTIES ENVIRONMENT SSS_TOOL_CACHE=${CMAKE_BINARY_DIR}/tool_cache)
set_tests_properties(hls_flow PROPERTIES COST 1000)
set_tests_properties(cosim_mismatch_report axi_stream_wrapper rtl_render route_top_small kill_resume_hls kill_resume_sweep sweep_quick
                     PROPERTIES DEPENDS hls_flow)

# CTest labels: unit (the C-simulation's Catch2 tests and the build's own checks, seconds), cli
# (the command line end to end, a minute or two), flow (XLS, Verilator, Yosys, nextpnr: minutes
# each). `ctest --preset quick` runs unit and cli; CI runs everything.
set_tests_properties(layers_refuse_upward_include trace_rejects_data_dependent_branch tool_cache PROPERTIES LABELS unit)
set_tests_properties(cli_render cli_help accuracy_small install_relocatable bench_table1 PROPERTIES LABELS cli)
set_tests_properties(hls_flow cosim_mismatch_report axi_stream_wrapper four_state_reset_check ecp5_thin_products ecp5_dsp_registers ecp5_route_seeds rtl_render route_top_small sweep_quick fit_default fit_bunny
                     PROPERTIES LABELS flow)
