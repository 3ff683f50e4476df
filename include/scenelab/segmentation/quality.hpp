// Segmentation quality against per-point ground truth: under-segmentation error, over-segmentation
// count, the fraction of points in pure segments, and (organized frames) a boundary F-score with a
// pixel tolerance. The definitions are spelled out here and in docs/segmentation.md.
#pragma once

#include <cstdint>
#include <vector>

namespace scenelab {

struct QualityParams {
  double purity = 0.95;        ///< a segment is pure when its majority truth part has this share
  int boundary_tolerance = 2;  ///< pixels (Chebyshev) for the boundary score
};

/// All figures are over the evaluated points E: those with truth != kNone. N = |E|.
struct SegmentationQuality {
  std::size_t points = 0;      ///< N
  int truth_segments = 0;      ///< distinct truth labels in E
  int predicted_segments = 0;  ///< distinct predicted ids (kNone aside) in E
  /// (1/N) sum over truth parts G, sum over predicted segments S meeting G, of
  /// min(|S n G|, |S \ G|) (Neubert & Protzel's corrected under-segmentation error). Points
  /// with predicted kNone belong to no S. 0 is best.
  double under_segmentation_error = 0.0;
  /// sum over truth parts G of max(0, n_G - 1), n_G = number of predicted segments whose
  /// majority truth part is G: the segments beyond one per part. 0 is best.
  int over_segmentation_count = 0;
  /// Truth parts that are the majority of no predicted segment (lost in a bigger segment).
  int missed_truth_segments = 0;
  /// Share of E lying in predicted segments whose majority truth part covers >= purity of it.
  double pure_point_fraction = 0.0;
  /// Share of E with predicted kNone.
  double unassigned_fraction = 0.0;
  /// Organized inputs only (else -1). A pixel of E is a boundary pixel of a labelling when its
  /// right or lower neighbour in E has another label (both pixels are marked; kNone is a label).
  /// Recall: truth boundary pixels within `boundary_tolerance` of a predicted one; precision:
  /// predicted boundary pixels within the tolerance of a truth one; F1 their harmonic mean.
  double boundary_precision = -1.0;
  double boundary_recall = -1.0;
  double boundary_f1 = -1.0;
};

/// Compares `predicted` with `truth` (one entry per point, kNone = not evaluated / unassigned).
/// width, height > 0 describe an organized cloud (row-major) and enable the boundary score.
/// Throws InvalidArgument for mismatched sizes.
SegmentationQuality evaluate_segmentation(const std::vector<std::int32_t>& truth,
                                          const std::vector<std::int32_t>& predicted, int width = 0,
                                          int height = 0, const QualityParams& params = {});

}  // namespace scenelab

#include "scenelab/segmentation/detail/quality_impl.hpp"
