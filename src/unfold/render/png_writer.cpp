// PNG encoding with libpng into memory, then an atomic write.
#include <png.h>

#include <csetjmp>
#include <cstring>
#include <string>

#include "unfold/common/error.hpp"
#include "unfold/io/mesh_io.hpp"
#include "unfold/render/render.hpp"

namespace unfold::render {
namespace {

struct PngSink {
  std::string bytes;
  std::string error;
};

void sink_write(png_structp png, png_bytep data, png_size_t length) {
  auto* sink = static_cast<PngSink*>(png_get_io_ptr(png));
  sink->bytes.append(reinterpret_cast<const char*>(data), length);
}

void sink_flush(png_structp) {}

void on_error(png_structp png, png_const_charp message) {
  auto* sink = static_cast<PngSink*>(png_get_error_ptr(png));
  if (sink) sink->error = message ? message : "unknown libpng error";
  png_longjmp(png, 1);
}

void on_warning(png_structp, png_const_charp) {}

void check_image(const Image& image, const std::string& context) {
  if (image.width < 1 || image.height < 1)
    throw Error(context, "the image is empty (" + std::to_string(image.width) + " x " +
                             std::to_string(image.height) + " pixels)");
  if (image.rgb.size() != static_cast<std::size_t>(image.width) * image.height * 3)
    throw Error(context, "the image buffer does not hold width x height x 3 bytes");
}

// Kept out of encode_png so that no object with a destructor lives in the frame that calls setjmp.
bool encode(const Image& image, PngSink& sink) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &sink, on_error, on_warning);
  if (!png) {
    sink.error = "cannot create the libpng writer";
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    sink.error = "cannot create the libpng info";
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, &sink, sink_write, sink_flush);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width), static_cast<png_uint_32>(image.height), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 6);
  png_write_info(png, info);
  const std::size_t stride = static_cast<std::size_t>(image.width) * 3;
  for (int y = 0; y < image.height; ++y)
    png_write_row(png, const_cast<png_bytep>(image.rgb.data() + stride * static_cast<std::size_t>(y)));
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

std::string encode_png(const Image& image) {
  check_image(image, "png");
  PngSink sink;
  if (!encode(image, sink)) throw Error("png", "encoding failed: " + sink.error);
  return std::move(sink.bytes);
}

void write_png(const std::filesystem::path& path, const Image& image) {
  check_image(image, path.string());
  PngSink sink;
  if (!encode(image, sink)) throw Error(path.string(), "PNG encoding failed: " + sink.error);
  io::write_file_atomic(path, sink.bytes);
}

}  // namespace unfold::render
