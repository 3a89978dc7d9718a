// app/cli/prior_pictures.h — pictures of the anatomical prior for
// docs/validation.md (issue 11), rendered with VTK offscreen: the first
// modes of a shape model (mean ± 2 SD) and the plot of `trusmesh prior
// validate`'s table. Used by `trusmesh prior render` and `prior plot`
// (cmd_prior.cpp). Offscreen rendering still needs an X display here (VTK's
// X OpenGL window; run under xvfb-run on a headless machine).
#pragma once

#include "vspring/shape_model.h"

#include <string>
#include <vector>

namespace trusmesh::cli {

/// One PNG per mode, DIR/modeK.png for K = 1..modes (at most the model's):
/// columns -2 SD, mean, +2 SD; rows the anterior view (patient's left on the
/// right, superior up) and the view from the patient's left (anterior on the
/// left); the ±2 SD shapes coloured by their displacement from the mean
/// along its outward normal (mm). Model frame (world LPS axes, mm), at the
/// mean size. Each file written atomically; returns the paths written.
/// Throws std::invalid_argument for modes < 1, io::FileError if DIR is not a
/// writable folder or a PNG cannot be written.
std::vector<std::string> render_mode_pictures(const vspring::ShapeModel& model, int modes, const std::string& dir);

/// The leave-one-out table as a plot: reads `prior validate`'s CSV
/// (gland,scheme,count,seed,method,status,mean_mm,hausdorff_mm,dice,...),
/// averages the "ok" rows over glands and seeds, and draws mean distance,
/// Hausdorff distance and Dice against the number of contours, one line per
/// method and scheme ("model alone" as a level line), into one PNG
/// (atomically). Throws io::FileError naming the CSV if it is unreadable,
/// lacks the columns, or has no usable row.
void plot_validation(const std::string& csv_path, const std::string& png_path);

}  // namespace trusmesh::cli
