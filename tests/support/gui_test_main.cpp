// tests/support/gui_test_main.cpp — the main() of every studio GUI test: test
// discovery without a display; then a QApplication with the VTK surface
// format, and a temporary folder for this run that holds the settings
// (QSettings, INI), the user's data folder (XDG_DATA_HOME: recovery copies)
// and the files the tests write (run_path()); with TRUSMESH_TEST_XVFB=1, an
// X server of its own (private_display.h), so that test programs can run in
// parallel.
#include "tests/support/private_display.h"

#include <gtest/gtest.h>

#include <QApplication>
#include <QFileInfo>
#include <QSettings>
#include <QSurfaceFormat>
#include <QTemporaryDir>
#include <QVTKOpenGLNativeWidget.h>

#include <cstdio>
#include <memory>

namespace {
std::unique_ptr<QTemporaryDir> g_tmp;
}

namespace trusmesh::testing {
QString gui_run_folder() { return g_tmp ? g_tmp->path() : QString(); }
}  // namespace trusmesh::testing

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  if (::testing::GTEST_FLAG(list_tests)) return RUN_ALL_TESTS();  // test discovery at build time: no display
  trusmesh::testing::PrivateDisplay display;  // outlives the QApplication
  if (trusmesh::testing::private_display_wanted()) {
    std::string error;
    if (!display.start(&error)) {
      std::fprintf(stderr, "error: TRUSMESH_TEST_XVFB=1: %s\n", error.c_str());
      return 1;
    }
  }
  g_tmp = std::make_unique<QTemporaryDir>();
  qputenv("XDG_DATA_HOME", g_tmp->filePath("xdg-data").toLocal8Bit());  // before QApplication reads it
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  QApplication app(argc, argv);
  QSettings::setDefaultFormat(QSettings::IniFormat);
  QSettings::setPath(QSettings::IniFormat, QSettings::UserScope, g_tmp->path());
  QApplication::setOrganizationName("trusmesh-test");
  QApplication::setApplicationName(QFileInfo(QString::fromLocal8Bit(argv[0])).fileName());  // e.g. studio_gui_test
  const int rc = RUN_ALL_TESTS();
  g_tmp.reset();
  return rc;
}
