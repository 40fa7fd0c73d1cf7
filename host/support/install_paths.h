// Where the executable finds the project's files (data/, scripts/, the co-simulation benches and
// the RTL support modules): in the source tree when it runs from the build tree, or relative to
// itself (PREFIX/share/sss beside PREFIX/bin/sss) after `cmake --install`, so that an install
// can be moved as a whole.
#pragma once

#include <string>

namespace sss {

// PREFIX/share/sss when the executable is installed as PREFIX/bin/sss (the install layout of
// CMakeLists.txt), else the source tree it was built from.
std::string project_root();

// This executable's path, for the scripts that run it again (sweep, fit); throws when unknown.
std::string executable_path();

// $SSS_DATA_DIR, else project_root()/data: materials.json, profiles/, scenes/.
std::string data_dir();

// The Python of the HLS flow and the sweep: $SSS_PYTHON, else the project's virtualenv
// (project_root()/.venv, made by scripts/setup.sh), else the source tree's, else python3 on PATH.
std::string python_interpreter();

}  // namespace sss
