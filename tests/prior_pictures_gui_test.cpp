// `trusmesh prior render` and `trusmesh prior plot` (issue 11): the first
// modes of the shipped model and the plot of a validation table, rendered
// with VTK offscreen. Bad input exits 2 naming the file (no display needed);
// the pictures themselves need an X display (label gui: run under xvfb-run,
// skipped without DISPLAY): each PNG exists, has the expected size and is not
// blank (many non-white pixels, coloured ones where the ±2 SD shapes are).
#include "support/cli_run.h"

#include <zlib.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using namespace trusmesh::testing;

namespace {

/// An 8-bit RGB or RGBA PNG, decoded (zlib + the five scanline filters).
struct Image {
  int width = 0, height = 0, channels = 0;
  std::vector<uint8_t> pixels;  // row-major, channels per pixel
};

uint32_t be32(const std::string& s, size_t at) {
  return (uint32_t(uint8_t(s[at])) << 24) | (uint32_t(uint8_t(s[at + 1])) << 16) | (uint32_t(uint8_t(s[at + 2])) << 8) |
         uint32_t(uint8_t(s[at + 3]));
}

Image read_png(const std::string& path) {
  const std::string bytes = slurp(path);
  Image img;
  if (bytes.size() < 8 || bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0) return img;
  std::string idat;
  int depth = 0, colour = 0;
  for (size_t at = 8; at + 8 <= bytes.size();) {
    const uint32_t len = be32(bytes, at);
    const std::string type = bytes.substr(at + 4, 4);
    if (at + 12 + len > bytes.size()) return Image{};
    if (type == "IHDR") {
      img.width = int(be32(bytes, at + 8));
      img.height = int(be32(bytes, at + 12));
      depth = uint8_t(bytes[at + 16]);
      colour = uint8_t(bytes[at + 17]);
    } else if (type == "IDAT") {
      idat += bytes.substr(at + 8, len);
    }
    at += 12 + len;
  }
  if (depth != 8 || (colour != 2 && colour != 6)) return Image{};
  img.channels = colour == 2 ? 3 : 4;
  const size_t stride = size_t(img.width) * img.channels;
  std::vector<uint8_t> raw((stride + 1) * img.height);
  uLongf raw_len = raw.size();
  if (uncompress(raw.data(), &raw_len, reinterpret_cast<const Bytef*>(idat.data()), idat.size()) != Z_OK || raw_len != raw.size())
    return Image{};
  img.pixels.assign(stride * img.height, 0);
  for (int y = 0; y < img.height; ++y) {
    const uint8_t filter = raw[y * (stride + 1)];
    const uint8_t* in = &raw[y * (stride + 1) + 1];
    uint8_t* out = &img.pixels[y * stride];
    const uint8_t* up = y > 0 ? &img.pixels[(y - 1) * stride] : nullptr;
    for (size_t x = 0; x < stride; ++x) {
      const int a = x >= size_t(img.channels) ? out[x - img.channels] : 0, b = up ? up[x] : 0,
                c = (up && x >= size_t(img.channels)) ? up[x - img.channels] : 0;
      int v = in[x];
      if (filter == 1) v += a;
      else if (filter == 2) v += b;
      else if (filter == 3) v += (a + b) / 2;
      else if (filter == 4) {
        const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
        v += (pa <= pb && pa <= pc) ? a : (pb <= pc ? b : c);
      }
      out[x] = uint8_t(v);
    }
  }
  return img;
}

/// Fractions of pixels that are not (near) white, and that are coloured
/// (channels differ by more than 40: the red/blue displacement colours).
std::pair<double, double> ink(const Image& img) {
  long dark = 0, coloured = 0;
  const long n = long(img.width) * img.height;
  for (long i = 0; i < n; ++i) {
    const uint8_t* p = &img.pixels[i * img.channels];
    if (p[0] < 240 || p[1] < 240 || p[2] < 240) ++dark;
    if (std::max({p[0], p[1], p[2]}) - std::min({p[0], p[1], p[2]}) > 40) ++coloured;
  }
  return {double(dark) / n, double(coloured) / n};
}

bool have_display() {
  const char* d = std::getenv("DISPLAY");
  return d && *d;
}

class PriorPictures : public CliTest {};

}  // namespace

TEST_F(PriorPictures, BadInputExitsTwoNamingTheFile) {
  {
    std::ofstream(path("bad.json")) << "{\"format\": \"trusmesh.shape-model\", \"version\": 1}";
  }
  expect_bad_input(run_args({"prior", "render", path("bad.json"), "-o", path("out")}), path("bad.json"));
  expect_bad_input(run_args({"prior", "render", path("missing.json"), "-o", path("out")}), path("missing.json"));
  {
    std::ofstream(path("table.csv")) << "gland,count\nprostate_00,10\n";
  }
  expect_bad_input(run_args({"prior", "plot", path("table.csv"), "-o", path("plot.png")}), path("table.csv"));
  {
    std::ofstream(path("empty.csv")) << "gland,scheme,count,seed,method,status,mean_mm,hausdorff_mm,dice,fit_ms\n";
  }
  expect_bad_input(run_args({"prior", "plot", path("empty.csv"), "-o", path("plot.png")}), path("empty.csv"));
  expect_bad_input(run_args({"prior", "plot", path("missing.csv"), "-o", path("plot.png")}), path("missing.csv"));
  EXPECT_FALSE(fs::exists(path("plot.png")));
  // An output PNG in a folder that does not exist.
  {
    std::ofstream(path("ok.csv")) << "gland,scheme,count,seed,method,status,mean_mm,hausdorff_mm,dice,fit_ms\n"
                                  << "g,3,10,1,prior,ok,0.7,5.0,0.95,10\n";
  }
  expect_bad_input(run_args({"prior", "plot", path("ok.csv"), "-o", path("no/such/plot.png")}), path("no/such/plot.png"));
}

TEST_F(PriorPictures, TheFirstThreeModesAreDrawnAsShadedColouredSurfaces) {
  if (!have_display()) GTEST_SKIP() << "no DISPLAY: VTK's offscreen window needs X here (run under xvfb-run)";
  const CliResult r = run_args({"prior", "render", repo_file("data/models/prostate-msd16.json"), "-o", path("modes"), "--modes", "3"});
  ASSERT_EQ(r.code, 0) << r.err;
  for (int k = 1; k <= 3; ++k) {
    const std::string png = path("modes/mode" + std::to_string(k) + ".png");
    ASSERT_TRUE(fs::exists(png)) << png;
    const Image img = read_png(png);
    ASSERT_GT(img.width, 0) << png << " is not an 8-bit RGB(A) PNG";
    EXPECT_EQ(img.width, 3 * 300 + 110);
    EXPECT_EQ(img.height, 2 * 300 + 40);
    const auto [dark, coloured] = ink(img);
    EXPECT_GT(dark, 0.15) << png << ": six gland views should cover a good part of the picture";
    EXPECT_LT(dark, 0.8) << png << ": the background is white";
    EXPECT_GT(coloured, 0.02) << png << ": the ±2 SD shapes are coloured by their displacement";
  }
  EXPECT_FALSE(fs::exists(path("modes/mode4.png")));
  // More modes than the model has: as many as it has.
  const CliResult all = run_args({"prior", "render", "shipped", "-o", path("all"), "--modes", "20"});
  ASSERT_EQ(all.code, 0) << all.err;
  EXPECT_TRUE(fs::exists(path("all/mode10.png")));
  EXPECT_FALSE(fs::exists(path("all/mode11.png")));
}

TEST_F(PriorPictures, TheValidationTableIsPlotted) {
  if (!have_display()) GTEST_SKIP() << "no DISPLAY: VTK's offscreen window needs X here (run under xvfb-run)";
  {
    std::ofstream csv(path("prior-validation.csv"));
    csv << "gland,scheme,count,seed,method,status,mean_mm,hausdorff_mm,dice,fit_ms\n";
    for (const char* g : {"a", "b"})
      for (int count : {5, 10, 20}) {
        csv << g << ",3," << count << ",1,prior,ok," << 3.0 / count << "," << 40.0 / count << "," << 1 - 0.5 / count << ",10\n";
        csv << g << ",3," << count << ",1,vspring,ok," << 3.5 / count << "," << 45.0 / count << "," << 1 - 0.6 / count << ",10\n";
        csv << g << ",3," << count << ",1,rbf,n/a,nan,nan,nan,0\n";
      }
    csv << "a,3,5,1,model,ok,1.1,5.5,0.92,5\n";
  }
  const CliResult r = run_args({"prior", "plot", path("prior-validation.csv"), "-o", path("plot.png")});
  ASSERT_EQ(r.code, 0) << r.err;
  const Image img = read_png(path("plot.png"));
  ASSERT_GT(img.width, 0);
  EXPECT_EQ(img.width, 3 * 520);
  EXPECT_EQ(img.height, 480);
  const auto [dark, coloured] = ink(img);
  EXPECT_GT(dark, 0.005) << "axes, labels and lines";
  EXPECT_GT(coloured, 0.0005) << "the methods' coloured lines";
}
