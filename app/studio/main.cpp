// trusmesh-studio [IMAGE | SESSION.json] [--session SESSION.json] [--screenshot FILE.png]
//                 [--benchmark-reslice N] [--benchmark-fit N] [--size WxH]
//                 [--import-markups FILE.mrk.json] [--recovery ask|restore|discard] [--multisamples N]
//                 [--speckle off|median|curvature|anisotropic]
#include "app/memory_policy.h"
#include "app/studio/benchmark.h"
#include "app/studio/fit_benchmark.h"
#include "app/studio/fit/live_fit.h"
#include "app/studio/main_window.h"
#include "app/studio/export_actions.h"
#include "app/studio/recovery.h"
#include "app/studio/views/render_setup.h"
#include "app/studio/views/slice_coordinator.h"
#include "app/studio/views/slice_view_widget.h"
#include "io/speckle.h"

#include <QApplication>
#include <QCommandLineParser>
#include <QSurfaceFormat>
#include <QThread>
#include <QTimer>
#include <QVTKOpenGLNativeWidget.h>

#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

using trusmesh::studio::MainWindow;

int main(int argc, char** argv) {
  trusmesh::keep_freed_memory();  // app/memory_policy.h
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  // Qt's X11 platform plugin takes "-session ID" / "--session ID" (X session
  // management) out of argv inside QApplication, before the parser below
  // sees it: keep our --session's value first.
  QString early_session;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--session" || a == "-session") && i + 1 < argc)
      early_session = QString::fromLocal8Bit(argv[i + 1]);
    else if (a.rfind("--session=", 0) == 0)
      early_session = QString::fromLocal8Bit(a.substr(10).c_str());
  }
  QApplication app(argc, argv);
  QApplication::setOrganizationName("trusmesh");
  QApplication::setApplicationName("trusmesh-studio");
  QApplication::setApplicationVersion(TRUSMESH_VERSION);

  QCommandLineParser cli;
  cli.setApplicationDescription(
      "trusmesh studio: draw partial and full prostate contours on oblique slices of a 3D TRUS volume.\n"
      "With no IMAGE it opens the embedded demo phantom and its session.");
  cli.addHelpOption();
  cli.addVersionOption();
  cli.addPositionalArgument("IMAGE", "a 3D image (.mha .mhd .nrrd .nhdr .nii .nii.gz) or a session (.json)", "[IMAGE]");
  QCommandLineOption session_opt("session", "open this session (and the image it names)", "SESSION.json");
  QCommandLineOption shot_opt("screenshot", "render, save a PNG of the whole window and exit", "FILE.png");
  QCommandLineOption bench_opt("benchmark-reslice", "tilt the plane through N oblique positions, print timings, exit", "N");
  QCommandLineOption size_opt("size", "window size (default 1600x1000)", "WxH", "1600x1000");
  cli.addOptions({session_opt, shot_opt, bench_opt, size_opt});
  QCommandLineOption import_opt("import-markups",
                                "once the image is open, import this 3D Slicer markups file's curves as contours "
                                "(what File > Import Markups does)",
                                "FILE.mrk.json");
  QCommandLineOption recovery_opt("recovery",
                                  "a recovery copy of unsaved changes left by a crash: ask (default), restore, discard",
                                  "MODE", "ask");
  cli.addOptions({import_opt, recovery_opt});
  QCommandLineOption bench_fit_opt("benchmark-fit",
                                   "N times: delete a contour of the open session and add it back as a stroke end does; "
                                   "print the times to the warm preview and the cold fit on screen, exit",
                                   "N");
  cli.addOption(bench_fit_opt);
  QCommandLineOption msaa_opt("multisamples",
                              "multisample anti-aliasing of the views: N samples, or auto (default: off on software "
                              "OpenGL such as Mesa llvmpipe, where it doubles the cost of a frame; VTK's default on a GPU)",
                              "N|auto", "auto");
  cli.addOption(msaa_opt);
  QCommandLineOption speckle_opt("speckle",
                                 "once the image is open, show the slice with this speckle reduction (as View > Speckle "
                                 "reduction does): off, median, curvature (curvature-flow) or anisotropic "
                                 "(anisotropic-diffusion)",
                                 "FILTER");
  cli.addOption(speckle_opt);
  cli.process(app);

  const QStringList args = cli.positionalArguments();
  if (args.size() > 1) {
    std::fprintf(stderr, "error: at most one IMAGE (got %d)\n", static_cast<int>(args.size()));
    return 2;
  }
  int w = 1600, h = 1000;
  {
    const QStringList wh = cli.value(size_opt).split('x');
    bool ok1 = false, ok2 = false;
    if (wh.size() == 2) {
      w = wh[0].toInt(&ok1);
      h = wh[1].toInt(&ok2);
    }
    if (!ok1 || !ok2 || w < 400 || h < 300) {
      std::fprintf(stderr, "error: --size: expected WxH (at least 400x300), got '%s'\n", cli.value(size_opt).toLocal8Bit().constData());
      return 2;
    }
  }
  int bench = 0;
  if (cli.isSet(bench_opt)) {
    bool ok = false;
    bench = cli.value(bench_opt).toInt(&ok);
    if (!ok || bench < 1) {
      std::fprintf(stderr, "error: --benchmark-reslice: expected a positive number, got '%s'\n",
                   cli.value(bench_opt).toLocal8Bit().constData());
      return 2;
    }
  }
  const QString shot = cli.value(shot_opt);
  int bench_fit = 0;
  if (cli.isSet(bench_fit_opt)) {
    bool ok = false;
    bench_fit = cli.value(bench_fit_opt).toInt(&ok);
    if (!ok || bench_fit < 1) {
      std::fprintf(stderr, "error: --benchmark-fit: expected a positive number, got '%s'\n",
                   cli.value(bench_fit_opt).toLocal8Bit().constData());
      return 2;
    }
  }
  const bool batch = !shot.isEmpty() || bench > 0 || bench_fit > 0;
  {
    const QString m = cli.value(msaa_opt);
    bool ok = m == "auto";
    const int samples = ok ? -1 : m.toInt(&ok);
    if (!ok || samples > 16 || (m != "auto" && samples < 0)) {
      std::fprintf(stderr, "error: --multisamples: expected auto or 0-16, got '%s'\n", m.toLocal8Bit().constData());
      return 2;
    }
    trusmesh::studio::configure_multisampling(samples);
  }

  std::optional<trusmesh::SpeckleFilter> speckle;
  if (cli.isSet(speckle_opt)) {
    const QString v = cli.value(speckle_opt);
    const QString name = v == "curvature" ? "curvature-flow" : v == "anisotropic" ? "anisotropic-diffusion" : v;
    try {
      speckle = trusmesh::parse_speckle_filter(name.toStdString());
    } catch (const std::exception&) {
      std::fprintf(stderr, "error: --speckle: expected off, median, curvature or anisotropic, got '%s'\n",
                   v.toLocal8Bit().constData());
      return 2;
    }
  }

  MainWindow window;
  window.setBatchMode(batch);
  {
    const QString mode = cli.value(recovery_opt);
    using Answer = trusmesh::studio::Recovery::Answer;
    if (mode != "ask" && mode != "restore" && mode != "discard") {
      std::fprintf(stderr, "error: --recovery: expected ask, restore or discard, got '%s'\n", mode.toLocal8Bit().constData());
      return 2;
    }
    window.recovery()->setAnswer(mode == "restore" ? Answer::Restore : mode == "discard" ? Answer::Discard : Answer::Ask);
  }
  if (cli.isSet(import_opt)) {  // the same code path as the menu action, after the first load
    const QString markups = cli.value(import_opt);
    auto done = std::make_shared<bool>(false);
    QObject::connect(&window, &MainWindow::loaded, &window, [&window, markups, done, batch](bool ok) {
      if (*done || window.isLoading() || !ok) return;
      *done = true;
      if (!window.exportActions()->importMarkups(markups) && batch) QApplication::exit(2);
    });
  }
  if (speckle) {  // after the first load (which sets the session's own), as the menu would
    auto done = std::make_shared<bool>(false);
    QObject::connect(&window, &MainWindow::loaded, &window, [&window, speckle, done](bool ok) {
      if (*done || window.isLoading() || !ok) return;
      *done = true;
      window.setSpeckle(*speckle);
    });
  }
  window.resize(w, h);
  window.show();

  QString image = args.isEmpty() ? QString() : args.front();
  QString session = cli.isSet(session_opt) ? cli.value(session_opt) : early_session;
  if (session.isEmpty() && image.endsWith(".json", Qt::CaseInsensitive)) {
    session = image;
    image.clear();
  }

  if (batch) {
    QObject::connect(&window, &MainWindow::loaded, &app, [&](bool ok) {
      if (window.isLoading()) return;  // a session's image is still coming
      if (!ok) {
        QApplication::exit(2);
        return;
      }
      // Let the views settle at their final size, then do the job.
      QTimer::singleShot(300, &app, [&] {
        if (bench > 0) {
          const auto r = trusmesh::studio::run_reslice_benchmark(window, bench);
          std::cout << trusmesh::studio::format_benchmark(r) << std::flush;
          if (!shot.isEmpty()) window.resize(w, h);
        }
        if (bench_fit > 0) {
          const auto r = trusmesh::studio::run_fit_benchmark(window, bench_fit);
          std::cout << trusmesh::studio::format_fit_benchmark(r) << std::flush;
          if (!r.error.empty()) {
            QApplication::exit(2);
            return;
          }
        }
        if (!shot.isEmpty()) window.liveFit()->waitForFit(60000);  // the fitted surface in the picture
        if (!shot.isEmpty()) {
          for (int i = 0; i < 10; ++i) QApplication::processEvents();
          for (int i = 0; i < 200 && window.sliceView()->speckleRefinePending(); ++i) {  // the slice refined
            QApplication::processEvents(QEventLoop::AllEvents, 10);
            QThread::msleep(5);
          }
          const QImage img = window.grabWindow();
          if (img.isNull() || !img.save(shot, "PNG")) {
            std::fprintf(stderr, "error: %s: cannot write the screenshot\n", shot.toLocal8Bit().constData());
            QApplication::exit(2);
            return;
          }
          std::printf("screenshot: %s (%d x %d)\n", shot.toLocal8Bit().constData(), img.width(), img.height());
        }
        QApplication::exit(0);
      });
    });
  }

  // Open after the event loop starts, so the window is up while loading.
  QTimer::singleShot(0, &window, [&] {
    if (!session.isEmpty()) {
      window.openSession(session, image);  // an IMAGE given too replaces the one the session names
    } else if (!image.isEmpty()) {
      window.openImage(image);
    } else {
      window.openDefault();
    }
  });
  return app.exec();
}
