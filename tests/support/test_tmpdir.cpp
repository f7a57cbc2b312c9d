// Every test process of a build tree writes its files under that tree's own temporary folder
// (FERRO_TEST_TMPDIR, <build>/test-tmp), not the machine's /tmp: the tests' folders have fixed
// names (ferro_test_<name>), so two trees' suites run at once — the Release and the sanitizer
// pass, or two checkouts — would otherwise write into each other's. std::filesystem's
// temp_directory_path() and the `ferro` programs the CLI tests start both read TMPDIR.

#include <cstdlib>
#include <filesystem>

namespace {

[[maybe_unused]] const bool kTmpdirSet = [] {
  std::error_code error;
  std::filesystem::create_directories(FERRO_TEST_TMPDIR, error);
  return !error && ::setenv("TMPDIR", FERRO_TEST_TMPDIR, 1) == 0;
}();

}  // namespace
