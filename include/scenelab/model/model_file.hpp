// The versioned model file: a text file holding the label set, variant, label space, feature
// selection, binning thresholds, clique layout and weights, closed by a checksum line. Loading
// rejects any other version, a mismatched layout or a corrupted file with ModelError; saving
// writes a temporary file in the same folder and renames it (atomic on POSIX).
#pragma once

#include <filesystem>
#include <string>

#include "scenelab/model/model.hpp"

namespace scenelab {

inline constexpr int kModelFileVersion = 1;

/// The file's text for `model`.
std::string model_to_text(const Model& model);
/// Parses model_to_text's output; `where` names the source in errors. Throws ModelError.
Model model_from_text(const std::string& text, const std::string& where = "model");

/// Writes atomically. Throws IoError when the folder is not writable.
void save_model(const Model& model, const std::filesystem::path& path);
/// Throws IoError when unreadable, ModelError when not a valid model file of this version.
Model load_model(const std::filesystem::path& path);

}  // namespace scenelab

#include "scenelab/model/detail/model_file_impl.hpp"
