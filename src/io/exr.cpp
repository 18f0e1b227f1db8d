// OpenEXR through the OpenEXR 3 C++ API. Library exceptions are caught here and turned into
// UserErrors naming the file.
#include <Iex.h>
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIO.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfRgbaFile.h>
#include <ImfStringAttribute.h>

#include <algorithm>
#include <cstring>
#include <exception>
#include <fstream>
#include <limits>
#include <map>

#include "base/error.h"
#include "base/strings.h"
#include "io/codecs.h"

namespace relight::io::detail {
namespace {

/// OpenEXR output stream into a string (the file is then written atomically).
class MemoryOStream : public Imf::OStream {
 public:
  explicit MemoryOStream(const char* name) : Imf::OStream(name) {}
  void write(const char c[], int n) override {
    const std::size_t end = position_ + static_cast<std::size_t>(n);
    if (end > bytes_.size()) bytes_.resize(end);
    std::memcpy(bytes_.data() + position_, c, static_cast<std::size_t>(n));
    position_ = end;
  }
  std::uint64_t tellp() override { return position_; }
  void seekp(std::uint64_t pos) override { position_ = static_cast<std::size_t>(pos); }
  std::string take() { return std::move(bytes_); }

 private:
  std::string bytes_;
  std::size_t position_ = 0;
};

enum class Layout { rgb, rgba, luminance_chroma, single };

struct ExrPlan {
  Layout layout = Layout::rgb;
  std::string single;  ///< channel name for Layout::single
  int channels = 3;
};

ExrPlan plan(const std::string& name, const Imf::Header& header) {
  const Imf::ChannelList& list = header.channels();
  std::vector<std::string> names;
  for (auto it = list.begin(); it != list.end(); ++it) names.emplace_back(it.name());
  auto has = [&](const char* n) { return list.findChannel(n) != nullptr; };
  ExrPlan p;
  if (has("R") && has("G") && has("B")) {
    p.layout = has("A") ? Layout::rgba : Layout::rgb;
    p.channels = has("A") ? 4 : 3;
  } else if (has("Y") && (has("RY") || has("BY"))) {
    p.layout = Layout::luminance_chroma;
    p.channels = has("A") ? 4 : 3;
  } else if (names.size() == 1) {
    p.layout = Layout::single;
    p.single = names[0];
    p.channels = 1;
  } else if (has("Y") && names.size() == 2 && has("A")) {
    fail("{}: unsupported EXR channel set {{{}}}: grey with alpha is not read", name,
         join(names, ", "));
  } else if (has("Y")) {
    p.layout = Layout::single;
    p.single = names[static_cast<std::size_t>(
        std::find(names.begin(), names.end(), std::string_view("Y")) - names.begin())];
    p.channels = 1;
  } else {
    fail("{}: unsupported EXR channel set {{{}}}: expected R,G,B[,A], Y[,RY,BY] or one channel",
         name, names.empty() ? "" : join(names, ", "));
  }
  if (p.layout != Layout::luminance_chroma) {
    for (auto it = list.begin(); it != list.end(); ++it) {
      const bool used = p.layout == Layout::single
                            ? p.single == it.name()
                            : std::strcmp(it.name(), "R") == 0 ||
                                  std::strcmp(it.name(), "G") == 0 ||
                                  std::strcmp(it.name(), "B") == 0 ||
                                  (p.layout == Layout::rgba && std::strcmp(it.name(), "A") == 0);
      if (used && (it.channel().xSampling != 1 || it.channel().ySampling != 1))
        fail("{}: unsupported EXR: channel '{}' is subsampled", name, it.name());
    }
  }
  return p;
}

void string_attributes(const Imf::Header& header, Image& image) {
  for (auto it = header.begin(); it != header.end(); ++it) {
    if (const auto* s = dynamic_cast<const Imf::StringAttribute*>(&it.attribute()))
      image.attributes[it.name()] = s->value();
  }
}

template <typename Fn>
auto guarded(const std::string& name, const char* action, Fn&& fn) {
  try {
    return fn();
  } catch (const UserError&) {
    throw;
  } catch (const std::exception& e) {
    fail("{}: cannot {} OpenEXR file: {}", name, action, e.what());
  }
}

/// Bytes OpenEXR 3.1 reads for the value of a known fixed-size attribute type (whatever size
/// the file declares), or 0 for a type whose value it reads by the declared size.
std::size_t fixed_value_size(const std::string& type) {
  static const std::map<std::string, std::size_t> sizes = {
      {"box2i", 16},    {"box2f", 16},  {"chromaticities", 32}, {"compression", 1},
      {"double", 8},    {"envmap", 1},  {"float", 4},           {"int", 4},
      {"keycode", 28},  {"lineOrder", 1}, {"m33f", 36},         {"m33d", 72},
      {"m44f", 64},     {"m44d", 128},  {"rational", 8},        {"tiledesc", 9},
      {"timecode", 8},  {"v2i", 8},     {"v2f", 8},             {"v2d", 16},
      {"v3i", 12},      {"v3f", 12},    {"v3d", 24},            {"deepImageState", 1}};
  const auto it = sizes.find(type);
  return it == sizes.end() ? 0 : it->second;
}

/// Limits on what OpenEXR allocates when it opens a file, before it reads a pixel: buffers a
/// chunk of rows of the data window wide (16-256 rows; 27 rows of RGBA for a luminance/chroma
/// file) and, for a tiled file, a whole tile per thread, whatever the image's size. Without them
/// a header of a few hundred bytes could cost gigabytes and seconds. A data window of 65536
/// pixels holds every image of the kMaxPixels cap up to an aspect of 4096:1; 1 MiB a row is
/// 65536 pixels of four float channels; 64 MiB a tile is 2048 x 2048 of them (tiles are
/// usually 32-512 pixels).
constexpr long long kMaxDataWidth = 65536;
constexpr long long kMaxRowBytes = 1LL << 20;
constexpr long long kMaxTileBytes = 1LL << 26;

/// Walks the header attributes of an OpenEXR file the way OpenEXR 3.1 reads them (name, type
/// name, int32 size, value; an empty name ends a header; a multi-part file has several
/// headers, ended by an empty one) and fails when a value would need more bytes than the file
/// has left. OpenEXR allocates (and for strings zero-fills) a value's claimed size before
/// reading it: a 300-byte file could make it allocate 2 GiB. A small value cut short by the end
/// of the file is left to OpenEXR's own "early end of file" message, as is everything else.
/// Every header's data and display windows, channels and tile size are checked here too (the
/// kMaxPixels cap and the limits above), before OpenEXR sizes its buffers by them.
void check_header(const std::filesystem::path& path, const std::string& name) {
  constexpr long long kSmallValue = 1 << 20;
  std::ifstream in(path, std::ios::binary);
  if (!in) return;  // OpenEXR reports the open failure in its own words
  in.seekg(0, std::ios::end);
  const auto file_size = static_cast<long long>(in.tellg());
  in.seekg(0);
  char start[8] = {};
  if (!in.read(start, 8) || std::memcmp(start, "\x76\x2f\x31\x01", 4) != 0) return;
  const bool multi_part = (static_cast<unsigned char>(start[5]) & 0x10) != 0;
  auto read_word = [&](std::string& word) {  // a NUL-terminated name; false at end of file
    word.clear();
    for (char c; in.get(c);) {
      if (c == '\0') return true;
      if (word.size() < 256) word.push_back(c);
    }
    return false;
  };
  auto read_u32 = [&](std::uint32_t& v) { return static_cast<bool>(in.read(reinterpret_cast<char*>(&v), 4)); };
  auto need = [&](const std::string& attribute, long long bytes) {
    const long long left = file_size - static_cast<long long>(in.tellg());
    if (bytes <= left || bytes <= kSmallValue) return bytes <= left;
    fail("{}: corrupt OpenEXR header: attribute '{}' claims {} bytes, the file has {} left", name,
         attribute, bytes, left);
  };
  // What one header says about the buffers OpenEXR will allocate.
  struct Sizes {
    long long data_width = 0;
    long long pixel_bytes = 0;  ///< sum of the channels' sample sizes
    long long tile_x = 0, tile_y = 0;
  };
  auto check_sizes = [&](const Sizes& z) {
    if (z.data_width > kMaxDataWidth)
      fail("{}: OpenEXR data window {} pixels wide exceeds the limit of {} pixels", name,
           z.data_width, kMaxDataWidth);
    if (z.data_width * z.pixel_bytes > kMaxRowBytes)
      fail("{}: OpenEXR rows of {} bytes ({} pixels x {} bytes of channels) exceed the limit of "
           "{} bytes",
           name, z.data_width * z.pixel_bytes, z.data_width, z.pixel_bytes, kMaxRowBytes);
    if (z.tile_x > kMaxDataWidth || z.tile_y > kMaxDataWidth ||  // then the product fits
        z.tile_x * z.tile_y * std::max(z.pixel_bytes, 1LL) > kMaxTileBytes)
      fail("{}: OpenEXR tiles of {} x {} pixels ({} bytes of channels a pixel) exceed the limit "
           "of {} bytes a tile",
           name, z.tile_x, z.tile_y, z.pixel_bytes, kMaxTileBytes);
  };
  std::string attribute, type, channel;
  for (int headers = 0; headers < 1024; ++headers) {
    bool empty_header = true;
    Sizes sizes;
    while (read_word(attribute) && !attribute.empty()) {
      empty_header = false;
      std::uint32_t size = 0;
      if (!read_word(type) || !read_u32(size)) return;
      long long value = fixed_value_size(type);
      if (type == "chlist") {  // channel names and 16 bytes each, to an empty name
        while (read_word(channel) && !channel.empty()) {
          std::int32_t sample_type = 0;  // 0 uint, 1 half, 2 float
          if (!in.read(reinterpret_cast<char*>(&sample_type), 4)) return;
          in.seekg(12, std::ios::cur);  // pLinear, reserved, x and y sampling
          sizes.pixel_bytes += sample_type == 1 ? 2 : 4;
        }
        continue;
      }
      if (type == "preview") {  // width, height, then 4 bytes a pixel
        std::uint32_t w = 0, h = 0;
        if (!read_u32(w) || !read_u32(h)) return;
        value = static_cast<double>(w) * h > 1e18 ? std::numeric_limits<long long>::max()
                                                  : 4LL * w * h;
      } else if (value == 0) {
        if (static_cast<std::int32_t>(size) < 0)
          fail("{}: corrupt OpenEXR header: attribute '{}' has a negative size", name, attribute);
        value = size;
      }
      if (!need(attribute, value)) return;
      if (type == "box2i" &&  // 16 bytes, whatever size the file declares
          (attribute == "dataWindow" || attribute == "displayWindow")) {
        std::int32_t box[4] = {};
        if (!in.read(reinterpret_cast<char*>(box), sizeof box)) return;
        const long long w = static_cast<long long>(box[2]) - box[0] + 1;
        const long long h = static_cast<long long>(box[3]) - box[1] + 1;
        if (w <= 0 || h <= 0)
          fail("{}: corrupt OpenEXR header: {} of {} x {} pixels", name, attribute, w, h);
        if (static_cast<std::uint64_t>(w) * static_cast<std::uint64_t>(h) > kMaxPixels)
          fail("{}: OpenEXR {} of {} x {} pixels exceeds the limit of {} pixels", name, attribute,
               w, h, kMaxPixels);
        if (attribute == "dataWindow") sizes.data_width = w;
        continue;
      }
      if (type == "tiledesc") {  // x size, y size (uint32), then the level mode byte
        std::uint32_t tx = 0, ty = 0;
        if (!read_u32(tx) || !read_u32(ty)) return;
        sizes.tile_x = tx;
        sizes.tile_y = ty;
        in.seekg(value - 8, std::ios::cur);
        continue;
      }
      in.seekg(value, std::ios::cur);
    }
    if (!empty_header) check_sizes(sizes);  // the header was read to its end
    if (!in || !multi_part || empty_header) return;
  }
}

/// Rows of the data window read at a time when it is wider than the display window (overscan)
/// or luminance/chroma: about 4 M pixels, and at least 32 rows (OpenEXR's chunks are 1-32 rows).
int strip_rows(long long data_width) {
  return static_cast<int>(std::max<long long>(32, (1LL << 22) / data_width));
}

}  // namespace

ImageInfo exr_info(const std::filesystem::path& path) {
  const std::string name = path.string();
  check_header(path, name);
  return guarded(name, "read", [&] {
    Imf::InputFile file(path.c_str());
    // The image is the display window (what viewers show); see read_exr().
    const Imath::Box2i dw = file.header().displayWindow();
    const long long w = static_cast<long long>(dw.max.x) - dw.min.x + 1;
    const long long h = static_cast<long long>(dw.max.y) - dw.min.y + 1;
    check_dimensions(name, w, h);
    check_dimensions(name,
                     static_cast<long long>(file.header().dataWindow().max.x) -
                         file.header().dataWindow().min.x + 1,
                     static_cast<long long>(file.header().dataWindow().max.y) -
                         file.header().dataWindow().min.y + 1);
    return ImageInfo{static_cast<int>(w), static_cast<int>(h), plan(name, file.header()).channels,
                     "exr"};
  });
}

Image read_exr(const std::filesystem::path& path) {
  const std::string name = path.string();
  check_header(path, name);
  return guarded(name, "read", [&] {
    Imf::InputFile file(path.c_str());
    const Imf::Header& header = file.header();
    // The image is the display window (what viewers show): a crop render or a file with
    // overscan has a data window that differs. Display pixels the data window does not cover
    // are 0; data rows and columns outside the display window are not kept, and rows outside
    // it are not read.
    const Imath::Box2i dw = header.dataWindow();
    const Imath::Box2i disp = header.displayWindow();
    const long long data_w = static_cast<long long>(dw.max.x) - dw.min.x + 1;
    check_dimensions(name, data_w, static_cast<long long>(dw.max.y) - dw.min.y + 1);
    const long long w = static_cast<long long>(disp.max.x) - disp.min.x + 1;
    const long long h = static_cast<long long>(disp.max.y) - disp.min.y + 1;
    check_dimensions(name, w, h);
    const ExrPlan p = plan(name, header);
    if (!file.isComplete())
      fail("{}: truncated or incomplete OpenEXR file: some pixel data is missing", name);
    Image image(static_cast<int>(w), static_cast<int>(h), p.channels);
    string_attributes(header, image);
    const int x0 = std::max(dw.min.x, disp.min.x), x1 = std::min(dw.max.x, disp.max.x);
    const int y0 = std::max(dw.min.y, disp.min.y), y1 = std::min(dw.max.y, disp.max.y);
    if (x0 > x1 || y0 > y1) return image;  // no data pixel is displayed
    const auto ch = static_cast<std::size_t>(p.channels);
    auto out = [&](int x, int y) { return image.pixel(x - disp.min.x, y - disp.min.y); };

    if (p.layout == Layout::luminance_chroma) {
      // Luminance/chroma files need OpenEXR's RGBA interface to reconstruct RGB.
      Imf::RgbaInputFile rgba(path.c_str());
      const int rows = strip_rows(data_w);
      std::vector<Imf::Rgba> strip(static_cast<std::size_t>(data_w) * static_cast<std::size_t>(rows));
      for (int ys = y0; ys <= y1; ys += rows) {
        const int ye = std::min(y1, ys + rows - 1);
        rgba.setFrameBuffer(strip.data() - dw.min.x - static_cast<std::ptrdiff_t>(ys) * data_w, 1,
                            static_cast<std::size_t>(data_w));
        rgba.readPixels(ys, ye);
        for (int y = ys; y <= ye; ++y)
          for (int x = x0; x <= x1; ++x) {
            const Imf::Rgba& s = strip[static_cast<std::size_t>(y - ys) * static_cast<std::size_t>(data_w) +
                                       static_cast<std::size_t>(x - dw.min.x)];
            float* dst = out(x, y);
            dst[0] = s.r;
            dst[1] = s.g;
            dst[2] = s.b;
            if (ch == 4) dst[3] = s.a;
          }
      }
      return image;
    }

    std::vector<std::string> names;
    if (p.layout == Layout::single) {
      names = {p.single};
    } else {
      names = {"R", "G", "B"};
      if (p.layout == Layout::rgba) names.emplace_back("A");
    }
    const std::size_t xs = sizeof(float) * ch;
    if (dw.min.x >= disp.min.x && dw.max.x <= disp.max.x) {
      // Every data column is displayed: OpenEXR writes the rows straight into the image.
      Imf::FrameBuffer fb;
      const std::size_t ys = xs * static_cast<std::size_t>(w);
      for (std::size_t c = 0; c < names.size(); ++c)
        fb.insert(names[c], Imf::Slice::Make(Imf::FLOAT, image.data.data() + c, disp, xs, ys));
      file.setFrameBuffer(fb);
      file.readPixels(y0, y1);
      return image;
    }
    // Overscan: strips of data rows, of which the displayed columns are kept.
    const int rows = strip_rows(data_w);
    const std::size_t ys = xs * static_cast<std::size_t>(data_w);
    std::vector<float> strip(static_cast<std::size_t>(data_w) * static_cast<std::size_t>(rows) * ch);
    for (int y_start = y0; y_start <= y1; y_start += rows) {
      const int y_end = std::min(y1, y_start + rows - 1);
      const Imath::Box2i origin(Imath::V2i(dw.min.x, y_start), Imath::V2i(dw.max.x, y_end));
      Imf::FrameBuffer fb;
      for (std::size_t c = 0; c < names.size(); ++c)
        fb.insert(names[c], Imf::Slice::Make(Imf::FLOAT, strip.data() + c, origin, xs, ys));
      file.setFrameBuffer(fb);
      file.readPixels(y_start, y_end);
      for (int y = y_start; y <= y_end; ++y) {
        const float* src = strip.data() + (static_cast<std::size_t>(y - y_start) * static_cast<std::size_t>(data_w) +
                                           static_cast<std::size_t>(x0 - dw.min.x)) * ch;
        std::copy(src, src + static_cast<std::size_t>(x1 - x0 + 1) * ch, out(x0, y));
      }
    }
    return image;
  });
}

std::string encode_exr(const std::string& name, const Image& image, ExrPixelType pixel,
                       ExrCodec codec) {
  return guarded(name, "write", [&] {
    Imf::Header header(image.width, image.height);
    header.compression() = codec == ExrCodec::piz ? Imf::PIZ_COMPRESSION : Imf::ZIP_COMPRESSION;
    if (codec == ExrCodec::zip_fast) header.zipCompressionLevel() = 1;
    for (const auto& [key, value] : image.attributes) {
      if (header.find(key) != header.end())
        fail("{}: attribute '{}' clashes with a standard OpenEXR attribute", name, key);
      header.insert(key, Imf::StringAttribute(value));
    }
    const Imf::PixelType type = pixel == ExrPixelType::half ? Imf::HALF : Imf::FLOAT;
    std::vector<const char*> names;
    if (image.channels == 1)
      names = {"Y"};
    else if (image.channels == 3)
      names = {"R", "G", "B"};
    else if (image.channels == 4)
      names = {"R", "G", "B", "A"};
    else
      fail("{}: OpenEXR writes 1, 3 or 4 channels, the image has {}", name, image.channels);
    for (const char* n : names) header.channels().insert(n, Imf::Channel(type));
    // Half: saturate to +-65504 first, so large finite values never become Inf.
    std::vector<std::uint16_t> halves;
    if (pixel == ExrPixelType::half) {
      halves.resize(image.data.size());
      halves_from_floats(image.data.data(), halves.data(), halves.size());
    }
    const std::size_t element = pixel == ExrPixelType::half ? 2 : 4;
    const std::size_t xs = element * static_cast<std::size_t>(image.channels);
    const std::size_t ys = xs * static_cast<std::size_t>(image.width);
    const char* base = pixel == ExrPixelType::half
                           ? reinterpret_cast<const char*>(halves.data())
                           : reinterpret_cast<const char*>(image.data.data());
    Imf::FrameBuffer fb;
    for (std::size_t c = 0; c < names.size(); ++c)
      fb.insert(names[c], Imf::Slice(type, const_cast<char*>(base + c * element), xs, ys));
    MemoryOStream stream(name.c_str());
    {
      Imf::OutputFile file(stream, header);
      file.setFrameBuffer(fb);
      file.writePixels(image.height);
    }
    return stream.take();
  });
}

}  // namespace relight::io::detail
