// What lets a killed run resume safely: SHA-256 (checked against the published FIPS 180-2 digests
// and against coreutils' sha256sum, a second implementation), the content manifest that a cache
// entry must pass before it is reused, and the removal of the temporaries of killed writers.
#include "host/support/content_manifest.h"
#include "host/support/files.h"
#include "host/support/sha256.h"

#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace sss;

namespace {

std::string scratch(const std::string& name) {
  const std::string dir = (fs::temp_directory_path() / ("sss_resume_" + name + std::to_string(getpid()))).string();
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void write(const std::string& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

std::string sha256sum_of(const std::string& path) {
  FILE* pipe = popen(("sha256sum '" + path + "'").c_str(), "r");
  REQUIRE(pipe != nullptr);
  char digest[65] = {};
  const std::size_t got = std::fread(digest, 1, 64, pipe);
  pclose(pipe);
  REQUIRE(got == 64);
  return digest;
}

// A process id that is certainly not running: a child that has exited and been reaped.
pid_t finished_process() {
  const pid_t child = fork();
  if (child == 0) _exit(0);
  int status = 0;
  waitpid(child, &status, 0);
  return child;
}

}  // namespace

TEST_CASE("SHA-256 gives the published FIPS 180-2 digests", "[resume]") {
  CHECK(sha256_hex("") == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  CHECK(sha256_hex("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  CHECK(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq") ==
        "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  CHECK(sha256_hex(std::string(1000000, 'a')) == "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST_CASE("SHA-256 agrees with sha256sum at every padding length", "[resume]") {
  // Lengths 0..130 cross the one- and two-block paddings (55/56 and 119/120 bytes) and whole blocks.
  const std::string dir = scratch("lengths");
  std::string bytes;
  for (int length = 0; length <= 130; ++length) {
    write(dir + "/m", bytes);
    INFO("length " << length);
    CHECK(sha256_hex(bytes) == sha256sum_of(dir + "/m"));
    bytes += static_cast<char>(37 * length + 11);  // every byte value class, high bit included
  }
  fs::remove_all(dir);
}

TEST_CASE("a content manifest vouches only for intact files", "[resume]") {
  const std::string dir = scratch("manifest");
  write(dir + "/report.json", "{\"a\": 1}\n");
  write(dir + "/image.exr", std::string("\x76\x2f\x31\x01\0\0\xff", 7));
  CHECK(content_manifest_problem(dir) == std::optional<std::string>("no SHA256SUMS"));
  write_content_manifest(dir, {"report.json", "image.exr"});
  CHECK_FALSE(content_manifest_problem(dir).has_value());

  SECTION("sha256sum -c accepts it (the same format)") {
    CHECK(std::system(("cd '" + dir + "' && sha256sum --quiet -c SHA256SUMS").c_str()) == 0);
  }
  SECTION("one flipped bit is found, and named") {
    write(dir + "/image.exr", std::string("\x76\x2f\x31\x01\0\0\xfe", 7));
    CHECK(content_manifest_problem(dir) == std::optional<std::string>("image.exr: its content differs from SHA256SUMS"));
  }
  SECTION("a truncated file is found") {
    write(dir + "/report.json", "{\"a\"");
    CHECK(content_manifest_problem(dir) == std::optional<std::string>("report.json: its content differs from SHA256SUMS"));
  }
  SECTION("a missing file is found") {
    fs::remove(dir + "/report.json");
    CHECK(content_manifest_problem(dir) == std::optional<std::string>("report.json: missing"));
  }
  SECTION("a damaged manifest is not trusted") {
    write(dir + "/SHA256SUMS", "e3b0c442  report.json\n");
    CHECK(content_manifest_problem(dir) == std::optional<std::string>("SHA256SUMS: a malformed line"));
    write(dir + "/SHA256SUMS", "");
    CHECK(content_manifest_problem(dir) == std::optional<std::string>("SHA256SUMS: lists no file"));
  }
  fs::remove_all(dir);
}

TEST_CASE("the temporaries of killed writers are removed, a live writer's kept", "[resume]") {
  const std::string dir = scratch("partials");
  const std::string dead = std::to_string(finished_process()), alive = std::to_string(getpid());
  fs::create_directories(dir + "/sub/fit.partial" + dead);                       // a folder being built
  for (const std::string& name : std::vector<std::string>{"report.partial" + dead + ".json", "beauty.partial" + alive + ".png",
                                  "notes.partial.txt", "sub/results.csv.partial" + dead, "x.partial12a"})
    write(dir + "/" + name, "x");
  CHECK(partial_writer("report.partial4711.json") == std::pair<long, std::string>(4711, "report.json"));
  CHECK(partial_writer("results.csv.partial4711") == std::pair<long, std::string>(4711, "results.csv"));
  CHECK(partial_writer("x.partial12a").first == 0);
  CHECK(partial_path(dir + "/report.json") == dir + "/report.partial" + alive + ".json");

  SECTION("only the named one") {
    remove_abandoned_partials(dir + "/sub", false, "fit");
    CHECK_FALSE(fs::exists(dir + "/sub/fit.partial" + dead));
    CHECK(fs::exists(dir + "/sub/results.csv.partial" + dead));
  }
  SECTION("one folder") {
    remove_abandoned_partials(dir, false);
    CHECK_FALSE(fs::exists(dir + "/report.partial" + dead + ".json"));
    CHECK(fs::exists(dir + "/sub/results.csv.partial" + dead));
  }
  SECTION("the whole tree") {
    remove_abandoned_partials(dir, true);
    CHECK_FALSE(fs::exists(dir + "/report.partial" + dead + ".json"));
    CHECK_FALSE(fs::exists(dir + "/sub/results.csv.partial" + dead));
    CHECK_FALSE(fs::exists(dir + "/sub/fit.partial" + dead));
  }
  CHECK(fs::exists(dir + "/beauty.partial" + alive + ".png"));  // its writer (this test) still runs
  CHECK(fs::exists(dir + "/notes.partial.txt"));
  CHECK(fs::exists(dir + "/x.partial12a"));
  fs::remove_all(dir);
}
