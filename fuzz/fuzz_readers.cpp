// libFuzzer target for the mesh readers (issue 12). One source, one binary per format: build with
// -DUNFOLD_FUZZ_FORMAT=N (see kFormats) via scripts/fuzz.sh. Every input must either parse or
// throw unfold::Error; anything else (a crash, a sanitizer report, another exception, a hang) is
// a bug. Parsed surfaces also go through io::check_surface, which must never throw.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <unistd.h>

#include "unfold/common/error.hpp"
#include "unfold/io/io_detail.hpp"
#include "unfold/io/mesh_io.hpp"
#include "unfold/io/surface_check.hpp"

#ifndef UNFOLD_FUZZ_FORMAT
#error "define UNFOLD_FUZZ_FORMAT (0 off, 1 obj, 2 ply, 3 stl, 4 medit, 5 tetgen, 6 xz, 7 gz)"
#endif

namespace {

void check(const unfold::io::SurfaceMesh& m) {
  const auto d = unfold::io::check_surface(m.V, m.F);
  (void)d.describe();
}

// Compressed input goes through a real file, as read_surface sees it.
void read_compressed(const uint8_t* data, size_t size, const char* suffix) {
  static const std::string path =
      (std::filesystem::temp_directory_path() / ("unfold_fuzz_" + std::to_string(::getpid()) + ".off" + suffix))
          .string();
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  check(unfold::io::read_surface(path));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  try {
    switch (UNFOLD_FUZZ_FORMAT) {
      case 0: check(unfold::io::detail::parse_off(bytes, "fuzz.off")); break;
      case 1: check(unfold::io::detail::parse_obj(bytes, "fuzz.obj")); break;
      case 2: check(unfold::io::detail::parse_ply(bytes, "fuzz.ply")); break;
      case 3: check(unfold::io::detail::parse_stl(bytes, "fuzz.stl")); break;
      case 4: (void)unfold::io::detail::parse_medit(bytes, "fuzz.mesh"); break;
      case 5: {  // .node and .ele split at the first NUL byte
        const size_t cut = bytes.find('\0');
        const std::string_view node = bytes.substr(0, cut);
        const std::string_view ele = cut == std::string_view::npos ? std::string_view() : bytes.substr(cut + 1);
        (void)unfold::io::detail::parse_tetgen(node, "fuzz.node", ele, "fuzz.ele");
        break;
      }
      case 6: read_compressed(data, size, ".xz"); break;
      case 7: read_compressed(data, size, ".gz"); break;
    }
  } catch (const unfold::Error&) {
    // the expected way to reject bad input
  }
  return 0;
}
