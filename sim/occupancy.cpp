#include "sim/occupancy.h"

#include <png.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "sim/input.h"
#include "sim/rng.h"

namespace mldm::sim {

namespace {

std::string ReadWholeFile(const std::string& path, std::int64_t max_bytes, const std::string& what) {
  RequireFileAtMost(path, max_bytes, what);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "", "cannot open the " + what);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in.good() && !in.eof()) throw InputError(path, "", "", "cannot read the " + what);
  return bytes;
}

void CheckSize(const std::string& path, std::int64_t width, std::int64_t height, const MapLimits& limits) {
  if (width <= 0 || height <= 0)
    throw InputError(path, "size", std::to_string(width) + " x " + std::to_string(height), "the image has no pixels");
  if (width > limits.max_cells || height > limits.max_cells || width * height > limits.max_cells)
    throw InputError(path, "size", std::to_string(width) + " x " + std::to_string(height),
                     "more cells than the limit of " + std::to_string(limits.max_cells));
}

// PGM: "P5" or "P2", then width, height and maxval as decimal text separated by whitespace,
// with '#' comments to the end of a line; P5's samples follow one whitespace byte, one byte
// each up to maxval 255 and two (most significant first) above.
RawImage ReadPgm(const std::string& path, const std::string& bytes, const MapLimits& limits) {
  std::size_t at = 2;
  auto skip_space = [&] {
    while (at < bytes.size()) {
      if (bytes[at] == '#') {
        while (at < bytes.size() && bytes[at] != '\n' && bytes[at] != '\r') ++at;
      } else if (std::isspace(static_cast<unsigned char>(bytes[at]))) {
        ++at;
      } else {
        break;
      }
    }
  };
  auto number = [&](const char* field) -> std::int64_t {
    skip_space();
    std::int64_t v = 0;
    const std::size_t start = at;
    while (at < bytes.size() && std::isdigit(static_cast<unsigned char>(bytes[at])) && at - start < 12) v = v * 10 + (bytes[at++] - '0');
    if (at == start) throw InputError(path, field, "", "expected a decimal number");
    if (at < bytes.size() && std::isdigit(static_cast<unsigned char>(bytes[at]))) throw InputError(path, field, "", "number too long");
    return v;
  };
  const bool binary = bytes[1] == '5';
  const std::int64_t width = number("width"), height = number("height");
  CheckSize(path, width, height, limits);
  const std::int64_t maxval = number("maxval");
  if (maxval < 1 || maxval > 65535) throw InputError(path, "maxval", std::to_string(maxval), "expected 1 to 65535");
  RawImage img;
  img.width = static_cast<int>(width);
  img.height = static_cast<int>(height);
  img.channels = 1;
  const std::size_t count = static_cast<std::size_t>(width * height);
  img.data.resize(count);
  auto scaled = [&](std::int64_t v, std::size_t k) -> std::uint8_t {
    if (v > maxval) throw InputError(path, "pixel " + std::to_string(k), std::to_string(v), "above maxval " + std::to_string(maxval));
    return static_cast<std::uint8_t>((v * 255 + maxval / 2) / maxval);
  };
  if (binary) {
    if (at >= bytes.size() || !std::isspace(static_cast<unsigned char>(bytes[at]))) throw InputError(path, "maxval", "", "expected one whitespace byte before the pixels");
    ++at;
    const std::size_t per = maxval > 255 ? 2 : 1;
    if (bytes.size() - at < count * per)
      throw InputError(path, "pixels", std::to_string(bytes.size() - at) + " bytes",
                       "the image is truncated: " + std::to_string(count * per) + " bytes expected");
    for (std::size_t k = 0; k < count; ++k) {
      const auto* p = reinterpret_cast<const unsigned char*>(bytes.data() + at + k * per);
      const std::int64_t v = per == 2 ? (std::int64_t{p[0]} << 8) | p[1] : p[0];
      img.data[k] = scaled(v, k);
    }
  } else {
    for (std::size_t k = 0; k < count; ++k) {
      skip_space();
      if (at >= bytes.size()) throw InputError(path, "pixels", std::to_string(k), "the image is truncated: " + std::to_string(count) + " pixels expected");
      img.data[k] = scaled(number(("pixel " + std::to_string(k)).c_str()), k);
    }
  }
  return img;
}

struct PngError {
  std::jmp_buf jump;
  char message[200] = "";
};

void OnPngError(png_structp png, png_const_charp message) {
  auto* e = static_cast<PngError*>(png_get_error_ptr(png));
  std::snprintf(e->message, sizeof e->message, "%s", message);
  std::longjmp(e->jump, 1);
}
void OnPngWarning(png_structp, png_const_charp) {}

struct PngSource {
  const std::string* bytes;
  std::size_t at;
};

void ReadPngBytes(png_structp png, png_bytep out, png_size_t n) {
  auto* src = static_cast<PngSource*>(png_get_io_ptr(png));
  if (src->bytes->size() - src->at < n) png_error(png, "truncated file");
  std::copy_n(src->bytes->data() + src->at, n, reinterpret_cast<char*>(out));
  src->at += n;
}

// The parts of a PNG read that must not hold C++ objects across setjmp: everything is plain.
bool DecodePng(const std::string& bytes, RawImage& img, std::vector<png_bytep>& rows, PngError& err, const MapLimits& limits,
               bool& too_large) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &err, OnPngError, OnPngWarning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    return false;
  }
  PngSource src{&bytes, 0};
  if (setjmp(err.jump)) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_set_read_fn(png, &src, ReadPngBytes);
  png_set_user_limits(png, 100000, 100000);
  png_read_info(png, info);
  const png_uint_32 w = png_get_image_width(png, info), h = png_get_image_height(png, info);
  if (static_cast<std::int64_t>(w) * h > limits.max_cells) {
    too_large = true;
    img.width = static_cast<int>(w);
    img.height = static_cast<int>(h);
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_set_expand(png);       // palette to RGB, grey below 8 bits to 8, tRNS to alpha
  png_set_scale_16(png);     // 16 bits to 8, rounded
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  img.width = static_cast<int>(w);
  img.height = static_cast<int>(h);
  img.channels = png_get_channels(png, info);
  if (png_get_rowbytes(png, info) != static_cast<std::size_t>(img.channels) * w) png_error(png, "unexpected row size");
  img.data.resize(static_cast<std::size_t>(w) * h * img.channels);
  rows.resize(h);
  for (png_uint_32 r = 0; r < h; ++r) rows[r] = img.data.data() + static_cast<std::size_t>(r) * w * img.channels;
  png_read_image(png, rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

RawImage ReadPng(const std::string& path, const std::string& bytes, const MapLimits& limits) {
  RawImage img;
  std::vector<png_bytep> rows;
  PngError err;
  bool too_large = false;
  if (!DecodePng(bytes, img, rows, err, limits, too_large)) {
    if (too_large) CheckSize(path, img.width, img.height, limits);
    throw InputError(path, "", "", std::string("not a readable PNG: ") + (err.message[0] ? err.message : "out of memory"));
  }
  CheckSize(path, img.width, img.height, limits);
  return img;
}

std::string YamlScalarText(const YAML::Node& n) {
  if (n.IsScalar()) return n.Scalar();
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a mapping";
  return "null";
}

double YamlNumber(const YAML::Node& n, const std::string& file, const std::string& field) {
  if (!n.IsScalar()) throw InputError(file, field, YamlScalarText(n), "expected a number");
  const std::string& text = n.Scalar();
  double v = 0.0;
  std::size_t used = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(v)) throw InputError(file, field, text, "expected a finite number");
  return v;
}

}  // namespace

namespace {
RawImage DecodeImage(const std::string& path, const std::string& bytes, const MapLimits& limits) {
  if (bytes.size() >= 2 && bytes[0] == 'P' && (bytes[1] == '5' || bytes[1] == '2')) return ReadPgm(path, bytes, limits);
  static const unsigned char kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (bytes.size() >= 8 && std::equal(kPngSignature, kPngSignature + 8, reinterpret_cast<const unsigned char*>(bytes.data())))
    return ReadPng(path, bytes, limits);
  throw InputError(path, "", "", "not a PGM (P5 or P2) or PNG image");
}
}  // namespace

RawImage ReadImage(const std::string& path, const MapLimits& limits) {
  return DecodeImage(path, ReadWholeFile(path, limits.max_file_bytes, "image"), limits);
}

namespace {
MapMeta ParseMapYaml(const std::string& text, const std::string& yaml_path) {
  YAML::Node doc;
  try {
    doc = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    std::string what = e.msg;
    if (!e.mark.is_null()) what += " at line " + std::to_string(e.mark.line + 1);
    throw InputError(yaml_path, "", "", "not valid YAML: " + what);
  }
  if (!doc.IsMap()) throw InputError(yaml_path, "", "", "expected a mapping of map_server fields (image, resolution, origin, ...)");
  MapMeta meta;
  std::vector<std::string> keys;
  for (const auto& kv : doc) {
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "(a key that is not a scalar)";
    if (std::find(keys.begin(), keys.end(), key) != keys.end()) throw InputError(yaml_path, key, "", "given twice");
    keys.push_back(key);
    static const char* const kKnown[] = {"image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode"};
    if (std::find_if(std::begin(kKnown), std::end(kKnown), [&](const char* k) { return key == k; }) == std::end(kKnown))
      throw InputError(yaml_path, key, "", "unknown field (expected image, resolution, origin, negate, occupied_thresh, free_thresh, mode)");
  }
  for (const char* required : {"image", "resolution", "origin"})
    if (!doc[required]) throw InputError(yaml_path, required, "", "missing");
  const YAML::Node image = doc["image"];
  if (!image.IsScalar() || image.Scalar().empty()) throw InputError(yaml_path, "image", YamlScalarText(image), "expected a file name");
  meta.image = image.Scalar();
  RequireUtf8(meta.image, yaml_path, "image");
  const std::filesystem::path image_path(meta.image);
  meta.image_path = image_path.is_absolute() ? meta.image : (std::filesystem::path(yaml_path).parent_path() / image_path).string();
  meta.resolution_m = YamlNumber(doc["resolution"], yaml_path, "resolution");
  if (!(meta.resolution_m > 0.0)) throw InputError(yaml_path, "resolution", doc["resolution"].Scalar(), "must be positive (metres a cell)");
  if (meta.resolution_m < 0.001 || meta.resolution_m > 100.0)
    throw InputError(yaml_path, "resolution", doc["resolution"].Scalar(), "expected 0.001 to 100 metres a cell");
  const YAML::Node origin = doc["origin"];
  if (!origin.IsSequence() || origin.size() != 3) throw InputError(yaml_path, "origin", YamlScalarText(origin), "expected [x, y, yaw]");
  meta.origin = {YamlNumber(origin[0], yaml_path, "origin[0]"), YamlNumber(origin[1], yaml_path, "origin[1]"),
                 YamlNumber(origin[2], yaml_path, "origin[2]")};
  if (std::fabs(meta.origin.theta) > 1000.0) throw InputError(yaml_path, "origin[2]", std::to_string(meta.origin.theta), "expected a yaw within 1000 rad");
  if (std::fabs(meta.origin.x) > 5000.0 || std::fabs(meta.origin.y) > 5000.0)
    throw InputError(yaml_path, "origin", std::to_string(meta.origin.x) + ", " + std::to_string(meta.origin.y), "more than 5 km from 0");
  if (doc["negate"]) {
    const YAML::Node n = doc["negate"];
    const std::string v = n.IsScalar() ? n.Scalar() : YamlScalarText(n);
    if (v == "0" || v == "false" || v == "False") meta.negate = false;
    else if (v == "1" || v == "true" || v == "True") meta.negate = true;
    else throw InputError(yaml_path, "negate", v, "expected 0 or 1 (or false, true)");
  }
  if (doc["occupied_thresh"]) meta.occupied_thresh = YamlNumber(doc["occupied_thresh"], yaml_path, "occupied_thresh");
  if (doc["free_thresh"]) meta.free_thresh = YamlNumber(doc["free_thresh"], yaml_path, "free_thresh");
  for (const auto& [field, v] : {std::pair<const char*, double>{"occupied_thresh", meta.occupied_thresh}, {"free_thresh", meta.free_thresh}})
    if (v < 0.0 || v > 1.0) throw InputError(yaml_path, field, std::to_string(v), "expected 0 to 1");
  if (meta.free_thresh >= meta.occupied_thresh)
    throw InputError(yaml_path, "free_thresh", std::to_string(meta.free_thresh),
                     "must be below occupied_thresh (" + std::to_string(meta.occupied_thresh) + ")");
  if (doc["mode"]) {
    const YAML::Node n = doc["mode"];
    const std::string v = n.IsScalar() ? n.Scalar() : YamlScalarText(n);
    if (v == "trinary") meta.mode = MapMode::kTrinary;
    else if (v == "scale") meta.mode = MapMode::kScale;
    else if (v == "raw") meta.mode = MapMode::kRaw;
    else throw InputError(yaml_path, "mode", v, "expected trinary, scale or raw");
  }
  return meta;
}
}  // namespace

MapMeta ReadMapYaml(const std::string& yaml_path, const MapLimits& limits) {
  return ParseMapYaml(ReadWholeFile(yaml_path, limits.max_yaml_bytes, "map YAML"), yaml_path);
}

int ClassifyPixel(const std::uint8_t* px, int channels, const MapMeta& meta) {
  const bool has_alpha = channels == 2 || channels == 4;
  const int colours = has_alpha ? channels - 1 : channels;
  const int alpha = has_alpha ? px[channels - 1] : 255;
  // Trinary averages the opacity in with the colours (map_server's long-standing behaviour).
  const bool average_alpha = meta.mode == MapMode::kTrinary && has_alpha;
  int sum = 0;
  for (int c = 0; c < colours; ++c) sum += px[c];
  if (average_alpha) sum += alpha;
  const double x = static_cast<double>(sum) / (average_alpha ? colours + 1 : colours);
  if (meta.mode == MapMode::kRaw) {
    const long v = std::lround(x);
    return v <= 100 ? static_cast<int>(v) : -1;
  }
  const double p = meta.negate ? x / 255.0 : (255.0 - x) / 255.0;
  if (meta.mode == MapMode::kScale && alpha < 255) return -1;
  if (p > meta.occupied_thresh) return 100;
  if (p < meta.free_thresh) return 0;
  if (meta.mode == MapMode::kTrinary) return -1;
  // As ROS 1's map_server computes it (1 + 98 ratio, truncated): always 1 to 99, neither free
  // nor occupied.
  return static_cast<int>(1.0 + 98.0 * (p - meta.free_thresh) / (meta.occupied_thresh - meta.free_thresh));
}

Vec2 OccupancyGrid::CellCenter(int i, int j) const {
  const double u = (i + 0.5) * resolution_m, v = (j + 0.5) * resolution_m;
  const double c = std::cos(origin.theta), s = std::sin(origin.theta);
  return {origin.x + c * u - s * v, origin.y + s * u + c * v};
}

bool OccupancyGrid::CellAt(Vec2 p, int& i, int& j) const {
  const double dx = p.x - origin.x, dy = p.y - origin.y;
  const double c = std::cos(origin.theta), s = std::sin(origin.theta);
  const double u = c * dx + s * dy, v = -s * dx + c * dy;
  const double fi = std::floor(u / resolution_m), fj = std::floor(v / resolution_m);
  if (fi < 0 || fj < 0 || fi >= width || fj >= height) return false;
  i = static_cast<int>(fi);
  j = static_cast<int>(fj);
  return true;
}

void OccupancyGrid::Bounds(Vec2& lo, Vec2& hi) const {
  const double w = width * resolution_m, h = height * resolution_m;
  const double c = std::cos(origin.theta), s = std::sin(origin.theta);
  lo = {1e300, 1e300};
  hi = {-1e300, -1e300};
  for (const auto& [u, v] : {std::pair{0.0, 0.0}, {w, 0.0}, {0.0, h}, {w, h}}) {
    const Vec2 p{origin.x + c * u - s * v, origin.y + s * u + c * v};
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y)};
  }
}

std::uint64_t BytesFingerprint(const std::string& bytes) {
  std::uint64_t h = 0x9E3779B97F4A7C15ull;
  const std::size_t n = bytes.size();
  for (std::size_t k = 0; k < n; k += 8) {
    std::uint64_t word = 0;
    for (std::size_t b = k; b < std::min(n, k + 8); ++b) word = (word << 8) | static_cast<unsigned char>(bytes[b]);
    h = Mix64(h ^ word);
  }
  return Mix64(h ^ static_cast<std::uint64_t>(n));
}

OccupancyGrid LoadOccupancyGrid(const std::string& yaml_path, const MapLimits& limits) {
  const std::string yaml_bytes = ReadWholeFile(yaml_path, limits.max_yaml_bytes, "map YAML");
  const MapMeta meta = ParseMapYaml(yaml_bytes, yaml_path);
  std::string image_bytes;
  RawImage img;
  try {
    image_bytes = ReadWholeFile(meta.image_path, limits.max_file_bytes, "image");
    img = DecodeImage(meta.image_path, image_bytes, limits);
  } catch (const InputError& e) {
    throw InputError(yaml_path, "image", meta.image, e.what());
  }
  OccupancyGrid g;
  g.width = img.width;
  g.height = img.height;
  g.resolution_m = meta.resolution_m;
  g.origin = meta.origin;
  {
    // The world holds the grid's rotated box and a cell more each way: at most 5 km across.
    OccupancyGrid box;
    box.width = img.width;
    box.height = img.height;
    box.resolution_m = meta.resolution_m;
    box.origin = meta.origin;
    Vec2 lo, hi;
    box.Bounds(lo, hi);
    const double extent = std::max(hi.x - lo.x, hi.y - lo.y) + 2.0 * meta.resolution_m;
    if (extent > 5000.0)
      throw InputError(yaml_path, "resolution", std::to_string(meta.resolution_m),
                       "the map is " + std::to_string(static_cast<long>(extent)) + " m across, more than 5 km");
  }
  g.value.resize(static_cast<std::size_t>(img.width) * img.height);
  for (int row = 0; row < img.height; ++row) {
    const int j = img.height - 1 - row;
    for (int i = 0; i < img.width; ++i)
      g.value[static_cast<std::size_t>(j) * img.width + i] = static_cast<std::int8_t>(
          ClassifyPixel(img.data.data() + (static_cast<std::size_t>(row) * img.width + i) * img.channels, img.channels, meta));
  }
  g.fingerprint = Mix64(BytesFingerprint(yaml_bytes) ^ Mix64(BytesFingerprint(image_bytes)));
  return g;
}

}  // namespace mldm::sim
