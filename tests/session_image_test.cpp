// Sessions that never lose work (io/session_image.h): a session refers to its
// image by a relative path and SHA-256. A moved session, a moved image, or a
// changed image gives a clear message and the contours still load — through
// io::load_session and through `trusmesh fit` (a warning; the fit goes on).
// A session and its image moved together are found again (Relocated), and
// relinking / rebasing keep the reference right.
#include "core/session/session.h"
#include "io/session_image.h"
#include "io/session_json.h"
#include "support/cli_run.h"
#include "support/sessions.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
namespace io = trusmesh::io;
using trusmesh::testing::CliResult;
using trusmesh::testing::sh_quote;

namespace {

class SessionImage : public trusmesh::testing::CliTest {
 protected:
  /// DIR/case/image.mha (any bytes: only the checksum matters here) and
  /// DIR/case/sessions/s.json referring to it as "../image.mha".
  void make(const std::string& image_bytes = "image bytes v1\n") {
    fs::create_directories(dir / "case" / "sessions");
    std::ofstream(dir / "case" / "image.mha", std::ios::binary) << image_bytes;
    trusmesh::Session s = trusmesh::testing::three_axis_loops(10, 8);
    session_path = (dir / "case" / "sessions" / "s.json").string();
    io::relink_image(s, session_path, (dir / "case" / "image.mha").string());
    io::write_session(session_path, s);
  }
  std::string session_path;
};

}  // namespace

TEST_F(SessionImage, RelinkStoresARelativePathAndTheChecksum) {
  make();
  const io::LoadedSession l = io::load_session(session_path);
  ASSERT_TRUE(l.session.image);
  EXPECT_EQ(l.session.image->path, "../image.mha");
  EXPECT_EQ(l.session.image->sha256, io::sha256_file((dir / "case" / "image.mha").string()));
  EXPECT_EQ(l.image.status, io::ImageStatus::Ok);
  EXPECT_TRUE(l.image.verified);
  EXPECT_EQ(l.image.message, "");
}

TEST_F(SessionImage, MovedSessionLoadsItsContoursWithAMessage) {
  make();
  fs::create_directories(dir / "elsewhere");
  const std::string moved = (dir / "elsewhere" / "s.json").string();
  fs::rename(session_path, moved);
  const io::LoadedSession l = io::load_session(moved);
  EXPECT_EQ(l.session.contours.size(), 3u);  // the contours, whole
  EXPECT_EQ(l.session.contours[2].points.size(), 24u);
  EXPECT_EQ(l.image.status, io::ImageStatus::Moved);
  EXPECT_NE(l.image.message.find("image '../image.mha' not found"), std::string::npos) << l.image.message;
  EXPECT_NE(l.image.message.find("the contours are loaded"), std::string::npos) << l.image.message;
  EXPECT_EQ(l.image.message.find('\n'), std::string::npos);
  // Pointing to the image again (the studio's "locate image") repairs it.
  trusmesh::Session s = l.session;
  io::relink_image(s, moved, (dir / "case" / "image.mha").string());
  EXPECT_EQ(s.image->path, "../case/image.mha");
  EXPECT_EQ(io::check_image(s, moved).status, io::ImageStatus::Ok);
}

TEST_F(SessionImage, ChangedImageLoadsTheContoursWithAMessage) {
  make();
  std::ofstream(dir / "case" / "image.mha", std::ios::binary) << "image bytes v2 (re-exported)\n";
  const io::LoadedSession l = io::load_session(session_path);
  EXPECT_EQ(l.session.contours.size(), 3u);
  EXPECT_EQ(l.image.status, io::ImageStatus::Changed);
  EXPECT_FALSE(l.image.verified);
  EXPECT_NE(l.image.message.find("has changed since the contours were drawn"), std::string::npos) << l.image.message;
  EXPECT_NE(l.image.message.find(l.session.image->sha256.substr(0, 12)), std::string::npos) << l.image.message;
  // Without verification (a quick open), the image is only looked for.
  EXPECT_EQ(io::load_session(session_path, false).image.status, io::ImageStatus::Ok);
}

TEST_F(SessionImage, SessionAndImageMovedTogetherAreFoundAgain) {
  make();
  fs::create_directories(dir / "usb");
  fs::copy_file(session_path, dir / "usb" / "s.json");
  fs::copy_file(dir / "case" / "image.mha", dir / "usb" / "image.mha");
  fs::remove_all(dir / "case");
  const io::LoadedSession l = io::load_session((dir / "usb" / "s.json").string());
  EXPECT_EQ(l.image.status, io::ImageStatus::Relocated);
  EXPECT_EQ(l.image.path, (dir / "usb" / "image.mha").string());
  EXPECT_NE(l.image.message.find("same name and SHA-256"), std::string::npos) << l.image.message;
  // A file of the same name with other bytes is not taken for the image.
  std::ofstream(dir / "usb" / "image.mha", std::ios::binary) << "another image\n";
  EXPECT_EQ(io::load_session((dir / "usb" / "s.json").string()).image.status, io::ImageStatus::Moved);
}

TEST_F(SessionImage, SavingElsewhereRebasesThePath) {
  make();
  trusmesh::Session s = io::read_session(session_path);
  const std::string to = (dir / "out" / "deeper" / "copy.json").string();
  fs::create_directories(dir / "out" / "deeper");
  io::rebase_image(s, session_path, to);
  EXPECT_EQ(s.image->path, "../../case/image.mha");
  io::write_session(to, s);
  EXPECT_EQ(io::load_session(to).image.status, io::ImageStatus::Ok);
}

// Through the command line: `fit` warns (one line naming the session) and
// fits the contours anyway; `convert` to another folder keeps the link.
TEST_F(SessionImage, FitWarnsAboutAMovedOrChangedImageAndFits) {
  make();
  const std::string out = path("out.stl");
  CliResult ok = run("fit " + sh_quote(session_path) + " -o " + sh_quote(out));
  ASSERT_EQ(ok.code, 0) << ok.err;
  EXPECT_EQ(ok.err.find("image"), std::string::npos) << ok.err;

  std::ofstream(dir / "case" / "image.mha", std::ios::binary) << "changed\n";
  CliResult changed = run("fit " + sh_quote(session_path) + " -o " + sh_quote(out));
  EXPECT_EQ(changed.code, 0) << changed.err;
  EXPECT_EQ(changed.err.rfind("warning: " + session_path + ": image ", 0), 0u) << changed.err;
  EXPECT_NE(changed.err.find("has changed since the contours were drawn"), std::string::npos) << changed.err;
  EXPECT_EQ(changed.out.rfind("fit: 3 contours", 0), 0u) << changed.out;

  fs::remove(dir / "case" / "image.mha");
  CliResult moved = run("fit " + sh_quote(session_path) + " -o " + sh_quote(out));
  EXPECT_EQ(moved.code, 0) << moved.err;
  EXPECT_NE(moved.err.find("not found"), std::string::npos) << moved.err;
  EXPECT_NE(moved.err.find("the contours are loaded"), std::string::npos) << moved.err;
  EXPECT_EQ(moved.out.rfind("fit: 3 contours", 0), 0u) << moved.out;
}
