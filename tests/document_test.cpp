// app/studio/model/document: what the studio opens and saves, headless (no
// Qt). Image paths are stored relative to the session and resolved back; a
// save writes the session with the image's relative path, checksum and
// window/level and makes the document's session file the saved one; a failed
// save names the file and changes nothing; opening a session resolves its
// image and warns when the checksum differs; the title and the dialogs'
// start follow the files open.
#include "app/studio/model/document.h"
#include "core/synthetic/shapes.h"
#include "io/image_io.h"
#include "io/session_json.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <unistd.h>

using namespace trusmesh;
using namespace trusmesh::studio;
namespace fs = std::filesystem;

namespace {

class DocumentTest : public ::testing::Test {
 protected:
  fs::path dir;
  void SetUp() override {
    dir = fs::temp_directory_path() /
          ("trusmesh_document_" + std::to_string(::getpid()) + "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir / "images");
    fs::create_directories(dir / "sessions");
  }
  void TearDown() override { fs::remove_all(dir); }
  std::string path(const std::string& name) const { return (dir / name).string(); }

  /// A small volume written as `name`; its LoadedImage as load_image gives it.
  LoadedImage image(const std::string& name) {
    Volume v;
    v.grid.size = {6, 5, 4};
    v.grid.spacing = Eigen::Vector3d(0.5, 0.5, 1.0);
    v.data.resize(static_cast<size_t>(v.grid.count()));
    for (size_t i = 0; i < v.data.size(); ++i) v.data[i] = static_cast<float>(i % 17);
    io::write_image(path(name), v, PixelType::Float32);
    return load_image(path(name), {});
  }
};

}  // namespace

TEST(DocumentPaths, ImagePathsAreStoredRelativeToTheSessionAndResolvedBack) {
  EXPECT_EQ(stored_image_path("/data/case/session.json", "/data/case/volume.mha"), "volume.mha");
  EXPECT_EQ(stored_image_path("/data/sessions/s.json", "/data/images/case.mha"), "../images/case.mha");
  EXPECT_EQ(resolve_image_path("/data/sessions/s.json", "../images/case.mha"), "/data/images/case.mha");
  EXPECT_EQ(resolve_image_path("/data/sessions/s.json", "/elsewhere/v.nrrd"), "/elsewhere/v.nrrd");
  for (const char* image : {"/data/case/volume.mha", "/data/images/x/case.nii.gz", "/tmp/v.mha"})
    EXPECT_EQ(resolve_image_path("/data/case/session.json", stored_image_path("/data/case/session.json", image)), image);
  EXPECT_EQ(stored_image_path("/data/s.json", ""), "");
  EXPECT_EQ(absolute_path("/a/b/../c/./d.json"), "/a/c/d.json");
  EXPECT_TRUE(fs::path(absolute_path("rel/x.json")).is_absolute());
}

TEST(DocumentPaths, TheSessionForSavingKeepsExtrasAndNamesTheImage) {
  Session s = demo_session();
  s.image = ImageRef{"old.mha", "ab", {{"note", "\"kept\""}}};
  s.display = Display{1, 2, {{"colormap", "\"grey\""}}, {}};
  const Session out = session_for_saving(s, "/data/case/session.json", "/data/case/images/v.mha", "cafe", WindowLevel{300, 40});
  ASSERT_TRUE(out.image && out.display);
  EXPECT_EQ(out.image->path, "images/v.mha");
  EXPECT_EQ(out.image->sha256, "cafe");
  EXPECT_EQ(out.image->extra.at("note"), "\"kept\"");
  EXPECT_EQ(out.display->window, 300);
  EXPECT_EQ(out.display->level, 40);
  EXPECT_EQ(out.display->extra.at("colormap"), "\"grey\"");
  EXPECT_EQ(out.contours.size(), s.contours.size());
  EXPECT_FALSE(session_for_saving(s, "/data/s.json", "", "", WindowLevel{}).image);  // the built-in phantom
}

TEST(DocumentPaths, RecentFilesAreSessionsByTheirJsonSuffix) {
  EXPECT_TRUE(is_session_file("/a/Session.JSON"));
  EXPECT_TRUE(is_session_file("c.mrk.json"));
  EXPECT_FALSE(is_session_file("/a/volume.mha"));
  EXPECT_FALSE(is_session_file("/a/json"));
}

TEST_F(DocumentTest, AFreshDocumentIsTheBuiltInPhantom) {
  const Document d;
  EXPECT_EQ(d.title_name(), "built-in phantom");
  EXPECT_EQ(d.save_as_start(), "");
  EXPECT_EQ(d.start_folder(), "");
  EXPECT_EQ(d.image_path(), "");
}

TEST_F(DocumentTest, AnOpenedImageIsANewSessionBesideIt) {
  const LoadedImage r = image("images/volume.mha");
  ASSERT_EQ(r.error, "");
  EXPECT_EQ(r.sha256, io::sha256_file(path("images/volume.mha")));
  ASSERT_TRUE(r.volume);
  EXPECT_EQ(r.volume->grid.size[0], 6);
  Document d;
  d.session_opened("/old/session.json", "/old/v.mha", "00");
  d.image_opened(r);
  EXPECT_EQ(d.image_path(), path("images/volume.mha"));
  EXPECT_EQ(d.image_sha256(), r.sha256);
  EXPECT_EQ(d.session_path(), "");
  EXPECT_EQ(d.title_name(), "volume.mha (new session)");
  EXPECT_EQ(d.save_as_start(), path("images/volume-session.json"));
  EXPECT_EQ(d.start_folder(), path("images"));
  // A file of that name exists (another session): the next free name.
  { std::ofstream(path("images/volume-session.json")) << "{}"; }
  EXPECT_EQ(d.save_as_start(), path("images/volume-session-2.json"));
}

TEST_F(DocumentTest, SavingWritesTheImageRelativeWithItsChecksumAndWindowLevel) {
  const LoadedImage r = image("images/volume.mha");
  Document d;
  d.image_opened(r);
  const Session s = demo_session();
  const std::string target = path("sessions/./case.json");
  ASSERT_EQ(d.save(s, target, WindowLevel{180, 60}), "");
  EXPECT_EQ(d.session_path(), path("sessions/case.json"));  // absolute, normal
  EXPECT_EQ(d.title_name(), "case.json");
  EXPECT_EQ(d.save_as_start(), path("sessions/case.json"));
  EXPECT_EQ(d.start_folder(), path("sessions"));
  const Session back = io::read_session(path("sessions/case.json"));
  ASSERT_TRUE(back.image && back.display);
  EXPECT_EQ(back.image->path, "../images/volume.mha");
  EXPECT_EQ(back.image->sha256, r.sha256);
  EXPECT_EQ(back.display->window, 180);
  EXPECT_EQ(back.display->level, 60);
  EXPECT_EQ(back.contours.size(), s.contours.size());
}

TEST_F(DocumentTest, AFailedSaveNamesTheFileAndChangesNothing) {
  Document d;
  d.session_opened(path("sessions/kept.json"), "", "");
  const std::string bad = path("no/such/folder/s.json");
  const std::string error = d.save(demo_session(), bad, WindowLevel{});
  EXPECT_EQ(error.rfind(bad, 0), 0u) << error;
  EXPECT_EQ(d.session_path(), path("sessions/kept.json"));
  EXPECT_FALSE(fs::exists(bad));
}

TEST_F(DocumentTest, OpeningASessionResolvesItsImageAndWarnsOfAChangedOne) {
  const LoadedImage r = image("images/volume.mha");
  Document d;
  d.image_opened(r);
  ASSERT_EQ(d.save(demo_session(), path("sessions/s.json"), WindowLevel{100, 50}), "");

  SessionToOpen o = read_session_to_open(path("sessions/../sessions/s.json"));
  EXPECT_EQ(o.path, path("sessions/s.json"));
  EXPECT_EQ(o.image, path("images/volume.mha"));
  EXPECT_EQ(o.expected_sha256, r.sha256);
  EXPECT_EQ(checksum_warning(o, r), "");
  LoadedImage other = r;
  other.sha256 = std::string(64, '0');
  const std::string warning = checksum_warning(o, other);
  EXPECT_NE(warning.find(r.path + ": the image has changed since the session " + o.path), std::string::npos) << warning;

  // An image given instead: no checksum to compare.
  o = read_session_to_open(path("sessions/s.json"), path("images/../images/volume.mha"));
  EXPECT_EQ(o.image, path("images/volume.mha"));
  EXPECT_EQ(o.expected_sha256, "");
  EXPECT_EQ(checksum_warning(o, other), "");

  // A session without an image keeps the current one (nothing to load).
  Session contours_only = demo_session();
  contours_only.image.reset();
  io::write_session(path("sessions/contours.json"), contours_only);
  EXPECT_EQ(read_session_to_open(path("sessions/contours.json")).image, "");

  // A bad session: FileError naming the file.
  std::ofstream(path("sessions/bad.json")) << "{";
  try {
    read_session_to_open(path("sessions/bad.json"));
    ADD_FAILURE() << "read";
  } catch (const io::FileError& e) {
    EXPECT_EQ(e.path(), path("sessions/bad.json"));
  }
}

TEST_F(DocumentTest, AVolumeOpensWithTheSessionsWindowLevelElseItsOwn) {
  const LoadedImage r = image("images/volume.mha");
  const WindowLevel automatic = volume_window_level(*r.volume);
  EXPECT_GT(automatic.window, 0);
  const WindowLevel none = opening_window_level(*r.volume, std::nullopt);
  EXPECT_EQ(none.window, automatic.window);
  EXPECT_EQ(none.level, automatic.level);
  const WindowLevel given = opening_window_level(*r.volume, Display{42, 7, {}, {}});
  EXPECT_EQ(given.window, 42);
  EXPECT_EQ(given.level, 7);
}

TEST_F(DocumentTest, ALoadNamesAMissingFileAndACancelledOneSaysSo) {
  const LoadedImage missing = load_image(path("images/none.mha"), {});
  EXPECT_FALSE(missing.volume);
  EXPECT_FALSE(missing.cancelled);
  EXPECT_EQ(missing.error.rfind(path("images/none.mha"), 0), 0u) << missing.error;
  image("images/volume.mha");
  const LoadedImage cancelled = load_image(path("images/volume.mha"), [](double) { return false; });
  EXPECT_TRUE(cancelled.cancelled);
  EXPECT_FALSE(cancelled.volume);
}

TEST(DocumentData, TheDataFolderFollowsTheEnvironment) {
  const char* before = std::getenv("TRUSMESH_DATA_DIR");
  const std::string saved = before ? before : "";
  ::setenv("TRUSMESH_DATA_DIR", "/srv/trusmesh-data", 1);
  EXPECT_EQ(data_dir(), "/srv/trusmesh-data");
  EXPECT_EQ(default_session_path(), "/srv/trusmesh-data/synthetic/phantom/session.json");
  if (before)
    ::setenv("TRUSMESH_DATA_DIR", saved.c_str(), 1);
  else
    ::unsetenv("TRUSMESH_DATA_DIR");
  EXPECT_EQ(fs::path(default_session_path()).filename(), "session.json");
}
