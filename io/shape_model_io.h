// io/shape_model_io.h — the shape-model file (format "trusmesh.shape-model",
// version 1, JSON; docs/formats.md, "Shape models"): the statistical shape
// model of vspring/shape_model.h plus where it came from and its licence.
// The shipped model (data/models/prostate-msd16.json) is also compiled in.
#pragma once

#include "io/atomic_file.h"
#include "vspring/shape_model.h"

#include <memory>
#include <string>
#include <vector>

namespace trusmesh::io {

/// One training input of a model.
struct ModelSource {
  std::string name;    ///< file name (no folder)
  std::string sha256;  ///< of the file's bytes
};

/// A model with its provenance.
struct ShapeModelFile {
  static constexpr int kFormatVersion = 1;
  vspring::ShapeModel model;
  std::string name;                  ///< short name, e.g. "prostate-msd16"
  std::string licence;               ///< SPDX id, e.g. "CC-BY-SA-4.0"
  std::string attribution;           ///< whom to cite
  std::vector<ModelSource> sources;  ///< training files, in training order
  std::string training;              ///< how it was trained (the command and its parameters)
};

/// The file's text: deterministic (same model, same bytes), numbers rounded
/// to 1e-6 mm (mean) and 1e-6 (unit mode vectors).
std::string shape_model_to_json(const ShapeModelFile& file);
/// Writes atomically; throws FileError(path, ...) if it cannot.
void write_shape_model(const std::string& path, const ShapeModelFile& file);

/// Parses a model file's text; `source` names it in errors. Throws
/// FileError(source, "PATH: problem") for anything malformed: not JSON, wrong
/// format or a newer version, missing fields, wrong sizes (mean, faces,
/// modes, variances against the resolution), non-finite numbers, variances
/// <= 0, face indices out of range.
ShapeModelFile shape_model_from_json(const std::string& text, const std::string& source);
/// Reads a file (FileError for a missing or unreadable file, as above).
ShapeModelFile read_shape_model(const std::string& path);

/// The model shipped with trusmesh (compiled in from
/// data/models/prostate-msd16.json); null if this build has none.
std::shared_ptr<const ShapeModelFile> shipped_shape_model();
/// The shipped model's ShapeModel (the same pointer on every call, so that
/// settings can be compared by it); null if this build has none.
std::shared_ptr<const vspring::ShapeModel> shipped_prior();
/// Where the shipped model comes from, for reports: "prostate-msd16 (shipped)".
std::string shipped_shape_model_label();

}  // namespace trusmesh::io
