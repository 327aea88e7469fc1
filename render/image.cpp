// PNG input/output through libpng's simplified API (png_image_*), which reports
// errors by return value instead of longjmp, so no C++ object crosses a setjmp.
#include "render/image.hpp"

#include "framework/core/temp_file.hpp"

#include <png.h>
#include <unistd.h>

#include <atomic>
#include <cstring>
#include <stdexcept>
#include <string>
#include <system_error>

namespace poltrack::render {

void write_png(const std::filesystem::path& path, const Image& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgba.size() != static_cast<std::size_t>(image.width) * image.height * 4)
    throw std::runtime_error("write_png: " + path.string() + ": image size and pixel buffer disagree");

  const std::filesystem::path tmp = temp_path_for(path);

  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = PNG_FORMAT_RGBA;
  if (!png_image_write_to_file(&png, tmp.c_str(), 0, image.rgba.data(), image.width * 4, nullptr)) {
    const std::string msg = png.message;
    png_image_free(&png);
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error("write_png: cannot write " + path.string() + ": " + msg);
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw std::runtime_error("write_png: cannot rename temporary file to " + path.string() + ": " + ec.message());
  }
}

Image read_png(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw std::runtime_error("read_png: " + path.string() + ": no such file");
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&png, path.c_str())) {
    const std::string msg = png.message;
    png_image_free(&png);
    throw std::runtime_error("read_png: " + path.string() + ": not a readable PNG: " + msg);
  }
  png.format = PNG_FORMAT_RGBA;  // RGB input gets alpha 255
  Image img;
  img.width = static_cast<int>(png.width);
  img.height = static_cast<int>(png.height);
  img.rgba.resize(PNG_IMAGE_SIZE(png));
  if (!png_image_finish_read(&png, nullptr, img.rgba.data(), img.width * 4, nullptr)) {
    const std::string msg = png.message;
    png_image_free(&png);
    throw std::runtime_error("read_png: " + path.string() + ": corrupt PNG: " + msg);
  }
  return img;
}

}  // namespace poltrack::render
