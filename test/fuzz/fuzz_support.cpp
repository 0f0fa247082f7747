#include "fuzz_support.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace tandem::fuzz {
namespace {

namespace fs = std::filesystem;

class Scratch {
 public:
  Scratch() : root_(fs::temp_directory_path() / ("tandem-fuzz-" + std::to_string(::getpid()))) {
    const fs::path source = TANDEM_SOURCE_DIR;
    fs::remove_all(root_);
    for (const char* dir : {"robots", "scenarios", "planner"}) fs::create_directories(root_ / dir);
    // Links, not copies: the loaders only read, and a harness starts in microseconds.
    for (const fs::path& dir : {source / "config/robots", source / "test/data/urdf"})
      for (const auto& entry : fs::directory_iterator(dir))
        fs::create_symlink(entry.path(), root_ / "robots" / entry.path().filename());
    fs::create_directory_symlink(source / "config/maps", root_ / "maps");
  }
  ~Scratch() {
    std::error_code ignored;
    fs::remove_all(root_, ignored);  // removes the links, not what they point to
  }
  const fs::path& root() const { return root_; }

 private:
  fs::path root_;
};

}  // namespace

std::string write_input(const std::string& relative, const std::uint8_t* data, std::size_t size) {
  static const Scratch scratch;
  const fs::path path = scratch.root() / relative;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out.flush()) throw std::runtime_error("cannot write " + path.string());
  return path.string();
}

void note_refusal(const char* what) {
  static const bool print = std::getenv("FUZZ_PRINT_ERRORS") != nullptr;
  if (print) std::fprintf(stderr, "refused: %s\n", what);
}

}  // namespace tandem::fuzz
