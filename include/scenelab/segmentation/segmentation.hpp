// Over-segmentation of a Scene by region growing, as in the paper's section "Segmentation" and
// its authors' code: PCA normals oriented towards each point's camera, then segments grown from
// seeds in a random (seeded) order through neighbours that are close and have similar normals.
// Fused multi-view clouds get a voxel variant of the same growth plus a merge pass (the defaults
// choose it automatically; docs/segmentation.md).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "scenelab/core/error.hpp"
#include "scenelab/core/scene.hpp"

namespace scenelab {

/// Thrown when a cloud has no point to segment (no points at all, or none with finite xyz).
class EmptyCloudError : public InvalidArgument {
  using InvalidArgument::InvalidArgument;
};

/// curvature_threshold value that turns the curvature test off (the paper's rule).
inline constexpr double kPaperCurvatureThreshold = 1.0;

/// What happens to the points of segments smaller than min_segment_size.
enum class SmallSegmentPolicy {
  /// Each such point takes the segment of its nearest point in a large segment within
  /// small_segment_merge_radius (repeated until nothing changes, so regions of small segments fill
  /// from their borders
  /// inward);
  /// the small
  /// segments that are still out of reach (isolated clusters) are kept as segments of their own.
  /// Every valid point ends in exactly one segment.
  merge_then_keep,
  /// As merge_then_keep, but the unreachable small segments are dropped (segment kNone).
  merge_then_drop,
  /// No merging: every small segment is dropped (its points get kNone), as PCL does.
  drop,
};

/// The order in which region growing picks its seeds.
enum class SeedOrder {
  random,            ///< a random permutation of the valid points, seeded by `seed` (the paper)
  lowest_curvature,  ///< flattest points first (as pcl::RegionGrowing), ties by point index
};

/// Which region growing segment_scene runs.
enum class GrowthMethod {
  /// points on organized single-view frames (the paper's rule, image fast path), voxels on every
  /// other cloud (fused, multi-view or unorganized).
  automatic,
  /// The paper's per-point rule everywhere (the general 3D path on clouds that are not organized
  /// single-view frames, unless use_organized_fast_path applies).
  points,
  /// The fused-scene variant: the points are grouped into voxels of voxel_size; normals by PCA over
  /// the voxel centroids within a depth-scaled radius; region growing over 26-adjacent voxels with
  /// a normal test against the neighbour (voxel_local_angle_deg, the paper's smoothness rule) and
  /// against the segment's own plane fit (voxel_region_angle_deg), and a step test (distance along
  /// the normal below the noise-scaled tolerance tau(d)); grown regions made of two parallel
  /// surfaces a small step apart are split (voxel_split_step); then adjacent segments with
  /// compatible planes and a step-free border are merged, and segments below
  /// voxel_min_segment_size points (voxel_min_segment_size_under_cap where the count stays within
  /// voxel_max_segments) are absorbed into their neighbours (small_segment_policy);
  /// segments still below voxel_leftover_size join a same-colour neighbour (the leftover merge);
  /// segments of two colours that meet at a sharp edge are cut in two, and each side once more
  /// (voxel_colour_split);
  /// beyond voxel_max_segments segments, the joins of least risk are made (the segment cap). Every
  /// point takes its voxel's segment, except the points of voxels at a segment border, which may
  /// go to an adjacent segment (voxel_border_points), and the slab edges (voxel_slab_edge).
  voxels,
};

const char* to_string(SmallSegmentPolicy policy);
const char* to_string(SeedOrder order);
const char* to_string(GrowthMethod method);

/// Region-growing parameters. The point-rule fields default to the paper's and its authors' code
/// (used on organized frames); the voxel_* fields to the fused-scene settings, which the default
/// `method` (automatic) applies to fused / unorganized clouds.
struct SegmentationParams {
  /// automatic (default): organized single-view frames -> points, any other cloud -> voxels.
  GrowthMethod method = GrowthMethod::automatic;
  /// A candidate point q joins when it is within distance_factor * d(q) of the segment point p
  /// it is reached from, d(q) being q's distance from its camera. 0.01 as the authors' code; the
  /// paper's text says 0.1 (set 0.1 for that).
  double distance_factor = 0.01;
  /// ... and when the angle between the (camera-oriented) normals of p and q is below this.
  double normal_angle_deg = 30.0;
  /// Not in the paper (an addition, as pcl::RegionGrowing's curvature test): a point whose
  /// curvature (lambda_min / sum of PCA eigenvalues, 0 flat .. 1/3 isotropic) exceeds this joins
  /// a segment but does not grow it further, so segments stop at creases instead of leaking
  /// around them through the gradual normal change of the PCA window. Any value >= 1 (e.g.
  /// kPaperCurvatureThreshold) disables it: the paper's rule exactly.
  double curvature_threshold = 0.02;
  /// Segments with fewer points are handled by small_segment_policy.
  int min_segment_size = 100;
  SmallSegmentPolicy small_segment_policy = SmallSegmentPolicy::merge_then_keep;
  /// Metres; how far a small segment's point may be from the large segment it is merged into.
  double small_segment_merge_radius = 0.05;
  SeedOrder seed_order = SeedOrder::random;
  std::uint64_t seed = 0;
  /// Unorganized (and fused) clouds: normals by PCA over about normal_neighbours points sampled
  /// evenly from the ball of radius normal_radius_factor * d(p) around the point (0.015 d spans
  /// about 8 Kinect pixels, as the organized window).
  double normal_radius_factor = 0.015;
  int normal_neighbours = 25;
  /// Organized frames: normals by PCA over a 5 x 5 grid of pixels spread over the window of
  /// (2w+1)^2 pixels around the point (every pixel for w <= 2, every (w/2)-th beyond) ...
  int organized_normal_window = 8;
  /// ... keeping only window points within normal_depth_gate * d(p) of p (no mixing of
  /// surfaces across depth discontinuities).
  double normal_depth_gate = 0.03;
  /// Use the image-neighbourhood fast path (8-connected pixels as growth neighbours) when the
  /// cloud is organized and single-view. false: always the general 3D path.
  bool use_organized_fast_path = true;
  /// Threads for normal estimation (the growth itself is sequential).
  int threads = 2;

  // ---- the voxel (fused-scene) method; see GrowthMethod::voxels -------------------------------
  /// Voxel edge, metres. The growth, normals and merge work on voxel centroids; labels go back
  /// to every point of the voxel.
  double voxel_size = 0.015;
  /// Normal support: the voxel centroids within max(voxel_normal_min_radius,
  /// voxel_normal_radius_factor * d) of the voxel, d its mean camera distance (the Kinect's depth
  /// noise grows as d^2, so far surfaces need a wider support).
  double voxel_normal_radius_factor = 0.03;
  double voxel_normal_min_radius = 0.03;
  /// Step tolerance tau(d) = voxel_step_base + voxel_step_per_d2 * d^2 (metres): a neighbour q
  /// of p joins only when both |n_p . (q - p)| and |n_q . (q - p)| are below tau(d_q); a merge
  /// needs the mean step across the shared border below tau / 2.
  double voxel_step_base = 0.006;
  double voxel_step_per_d2 = 0.002;
  /// The step test is also applied between q and the last voxel_step_ancestors voxels on the
  /// growth path to p (p's parent, grandparent, ...), so that a step spread over several voxels
  /// (a 2.4 cm board on a wall at 1.5 cm voxels) is still seen. 0: only p.
  int voxel_step_ancestors = 2;
  /// Smoothness between neighbouring voxels (the paper's rule, on voxel normals).
  double voxel_local_angle_deg = 15.0;
  /// Angle between a joining voxel's normal and the growing segment's plane fit: stops segments
  /// from creeping around creases through the gradual normal change of the PCA support.
  double voxel_region_angle_deg = 25.0;
  /// Adjacent segments merge when their plane fits are within this angle and the border between
  /// them is smooth (voxel_local_angle_deg) and step-free (tau).
  double voxel_merge_angle_deg = 10.0;
  /// Segments with fewer points are handled by small_segment_policy, at voxel level (see
  /// voxel_absorb_score for the merge_then_* order; drop: their points get kNone). The border
  /// points come later and may take a segment below this size again, or take all its points.
  /// Where the count allows, voxel_min_segment_size_under_cap replaces it after the first merge
  /// pass (in the absorption, the colour split's sides and the emptied segments).
  int voxel_min_segment_size = 300;
  /// Room under the cap (session 19): the whole pipeline after the first merge pass is first run
  /// with this minimum segment size instead (100: small pieces of other parts are kept as
  /// segments rather than absorbed into their neighbours). When that run still holds more than
  /// voxel_max_segments segments after the segment cap, its smallest segments below
  /// voxel_min_segment_size are absorbed, as many as it is over (not when merge_then_drop has
  /// dropped voxels); when its final count is over the cap, the run at voxel_min_segment_size is
  /// the result. So a scene gets the smaller minimum size only if its count stays within the cap
  /// (Segmentation::min_segment_size says which run stands). 0 (or a value >=
  /// voxel_min_segment_size, or no cap) turns it off. Costs a second run of those steps on the
  /// scenes that end over the cap.
  int voxel_min_segment_size_under_cap = 100;
  /// Absorption of small segments' voxels, first pass: a voxel x joins an adjacent large segment S
  /// through its settled neighbour t only when |n_S . (x - a_t)| / tau(d) + max(|colour -
  /// colour_t|, |colour - colour_a_t|) / voxel_colour_distance is below this, a_t being t's
  /// anchor (the grown voxel of S that t's chain of absorptions started from; t itself when t was
  /// grown): x lies on S's plane where S was grown and has the colour of t and of a_t (session 15:
  /// before, of t only, which let a chain drift in colour). What is left forms clusters, clusters
  /// of voxel_min_segment_size points become segments, the rest is absorbed (same score, no
  /// limit).
  double voxel_absorb_score = 2.0;
  /// Metres: small clusters that touch no settled voxel take the segment of the nearest settled
  /// voxel within this distance (then keep / drop as small_segment_policy says).
  double voxel_merge_radius = 0.5;
  /// Colour tests (clouds with RGB; 0 turns a test off), Euclidean distances of mean voxel RGB
  /// (0..255): a neighbour joins only when its colour is within voxel_colour_distance of the
  /// voxel it is reached from and of the voxel_step_ancestors voxels before it on the growth path
  /// (a colour edge blurred over a mixed voxel is still seen), and within
  /// voxel_region_colour_distance of the segment's mean colour. Not in the paper (as
  /// pcl::RegionGrowingRGB): it separates flat things on flat things (posters, boards and doors
  /// on walls; papers on desks) whose relief is below the noise.
  double voxel_colour_distance = 20.0;
  double voxel_region_colour_distance = 35.0;
  /// A merge needs the two segments' mean colours within voxel_merge_colour_distance (Euclidean)
  /// and within voxel_merge_chroma_distance after scaling both to their mean brightness (hue and
  /// saturation only: one wall lit and in shadow passes, a grey board on a cream wall does not).
  double voxel_merge_colour_distance = 45.0;
  double voxel_merge_chroma_distance = 15.0;
  /// Colour jump test of the merge passes (session 23; 0 turns it off): two segments of at least
  /// 500 voxels each whose mean colours are at least 16 apart are not merged when, over a border of
  /// at least 50 voxel pairs, the colours of the pairs' two voxels differ, on average along the
  /// line between the two means, by at least this share of the means' distance. The merges' wide
  /// limits above keep one wall whole in light and in shade (the growth parts it where the colour
  /// has drifted from the region's mean, and neighbours across such a border are alike); a board
  /// within 45 of its wall's colour meets the wall at a jump.
  double voxel_merge_colour_jump = 0.4;
  /// Brightness ratio tests (session 11; 0 turns a test off): the growth's colour tests (the
  /// voxel reached from, its ancestors and the segment's mean) and the merges' colour test also
  /// need (max(b_a, b_b) + 10) / (min(b_a, b_b) + 10) at most this, b being the mean of the three
  /// channels (0..255). Dark things differ by ratio, not by distance: a black leg panel (10, 10,
  /// 12) flush on a dark grey foot rail (27, 27, 30) is 30 apart (Euclidean), within the region's
  /// 35 and the merges' 45, but 1.84 in this ratio. It bites only in the dark: a step that passes
  /// voxel_colour_distance = 20 fails it only below a brightness of about 13.
  double voxel_colour_ratio = 1.5;
  double voxel_merge_colour_ratio = 1.5;
  /// Leftover merge, after the small-segment policy and the second merge pass (smallest first):
  /// a segment with fewer than voxel_leftover_size points joins the adjacent segment with which it
  /// shares the longest border, among those whose mean colour passes the merge pass's colour,
  /// chroma and brightness ratio limits and that are large, with all the leftovers joining one
  /// segment together at most 1 / voxel_leftover_ratio of its own size, or small as well with a
  /// union still below voxel_leftover_size. No plane test (fragments of folds, creases, legs); the
  /// ratio keeps wrong merges from spoiling the larger segment. 0 turns it off.
  int voxel_leftover_size = 1500;
  double voxel_leftover_ratio = 50.0;
  /// Session 5, leftover merge, off by default (0): a leftover that continues the neighbour's
  /// surface (mean normal within voxel_local_angle_deg of the neighbour's border voxels' mean
  /// normal, its centroid within tau(d) of their plane and of its own plane through them, and the
  /// merge pass's colour limits) may join a large segment as long as all leftovers joining it stay
  /// below 1 / voxel_leftover_surface_ratio of its own size (instead of voxel_leftover_ratio), and
  /// a small one whatever the union's size. At 10 it lowered the tuning scenes' counts (home 1 140
  /// -> 134) at no purity cost there, but cost a held-out scene 0.010 of pure share
  /// (docs/segmentation.md), so it is off.
  double voxel_leftover_surface_ratio = 0.0;
  /// Session 6, leftover merge, metres (0 turns it off): a leftover that joins no adjacent
  /// segment may join a segment that has voxels within this distance of its own (centroids) and
  /// whose surface it continues (the surface test above: normals within voxel_local_angle_deg of
  /// the near voxels' mean normal, centroids within tau(d) of each other's plane), under the
  /// merge pass's colour limits and the leftover merge's caps (1 / voxel_leftover_ratio of a
  /// large segment, a union below voxel_leftover_size with a small one): a piece of one surface
  /// (a wall, the floor, a bed top) cut off from the rest by an occlusion shadow. Off: at 5 and
  /// 10 cm it joined one leftover on the six tuning scenes (docs/segmentation.md, session 6).
  double voxel_leftover_gap = 0.0;
  /// Session 6, leftover merge, points (0 turns it off): a leftover may join an adjacent
  /// segment whose surface it continues (the surface test above) whatever their colours and the
  /// caps, as long as their union stays below this many points: the flush spines of a row of
  /// books, each of its own colour, or pieces of one board. A wrong join costs at most the union.
  /// Off: at 3000 it took home 1 from 138 to 133 segments (not into 30-120) and cost up to
  /// 0.0010 of pure share on the other tuning scenes (docs/segmentation.md, session 6). The
  /// colour split (voxel_colour_split, on by default) cuts such a union again when its colours
  /// are 16 or more apart and meet at a sharp edge: set it to 0 with this.
  int voxel_leftover_flush_size = 0;
  /// Session 5, merge pass: two segments that are layers of one surface (the registration error
  /// offsets one surface seen by two views along its normal, so the growth makes two overlapping
  /// segments) merge with a mean step up to 2.5 tau instead of tau / 2: at least this share of the
  /// smaller segment's voxels (of at least 100) touch the other and there are at least 3 voxel
  /// pairs per touching voxel (overlapping layers, not a border line). The plane, smoothness and
  /// colour tests still apply. 0 turns it off.
  double voxel_layer_overlap = 0.35;
  /// Session 5, merge pass, metres (0 turns it off): the region step test. A border of at least
  /// 20 voxel pairs merges only when the two sides' mean plane offset over the whole border (the
  /// mean of n . (x_a - x_b) over its voxel pairs, n the border voxels' mean normal) is at most
  /// this: averaged over many pairs its noise is far below the per-pair tolerance tau, so a
  /// 1-2 cm step between two faces (a drawer front behind a table top's edge, cushion fronts proud
  /// of a sofa frame) is seen. Layers of one surface (voxel_layer_overlap) are exempt. Off: at
  /// 5-7 mm it is neutral on the tuning scenes, whose mixed segments the growth makes (the merge
  /// pass never sees a border between their parts), and at 2-3 mm it costs up to 0.004 of pure
  /// share (docs/segmentation.md).
  double voxel_merge_region_step = 0.0;
  /// Session 6, metres (0 turns it off): split grown regions made of two parallel surfaces, after
  /// the growth and before the merge pass. The growth can reach from one surface to a parallel one
  /// about 1 cm in front of it (cushion fronts proud of a sofa frame) through a ramp of mixed
  /// voxels that no per-pair tolerance refuses. Each grown region of at least 60 voxels: its
  /// voxel centroids, smoothed over the region's 26-neighbourhood (twice), are cut in two by 1-D
  /// two-means of their offsets along the mean voxel normal, refined as two parallel planes (one
  /// normal, two offsets, each voxel to the nearer plane). The split is made when each side has at
  /// least 30 voxels and voxel_min_segment_size points, their planes are within 10 degrees, at
  /// most 35% of the smaller side's voxels touch the other (layers of one surface interleave),
  /// and the gap at the border (the height of one side's plane over the other's at the border
  /// pairs' midpoints, from plane fits to each side's voxels 2-5 hops from the border in 15 cm
  /// tiles: about 0 for a bend or a curved surface, whose tangent planes meet at the border) lies
  /// between this and 0.7 tau(d) (larger gaps are the sensor's: disparity terraces and layers of
  /// far walls), over at least 20 border pairs; and when each side is one connected piece (at
  /// most 5% of the region's voxels in fragments). Sides are tested again (2 levels); the merge
  /// passes (and the leftover merge) do not join the two sides of a split again. Tuned on the six
  /// tuning scenes: 6 mm (docs/segmentation.md).
  double voxel_split_step = 0.006;
  /// Session 6 (s6-cut), a second partition for voxel_split_step: 0 (the default) uses only the
  /// two-means cut of the offsets and its parallel-plane refinement above. Above 0, a region whose
  /// two-means partition the guards refuse is tried again with a step-following one started from
  /// it: each side gets its own plane (fit to its smoothed centroids) and the region's voxels are
  /// labelled by an s-t minimum cut (Boost.Graph's Boykov-Kolmogorov max flow) of a data term,
  /// each voxel's squared distance to each plane in units of half voxel_split_step (capped at 9),
  /// plus this weight per pair of adjacent voxels of different labels; planes and cut alternate
  /// (at most 5 rounds). The same guards then decide the split. Off by default: measured on the
  /// tuning scenes only (docs/segmentation.md, docs/results.md). In [0, 100].
  double voxel_split_cut_smoothness = 0.0;
  /// Session 7 (s7-seg), a third partition for voxel_split_step, tried on a region that the
  /// two-means (and the cut) partition leave whole: the *tilt band*. Next to a convex crease the
  /// voxel normals (PCA over several centimetres) tilt towards the other face, so a narrow face
  /// flush with the region (a table top's edge over its leg panel or drawer fronts, a cushion's
  /// front over a sofa's frame) shows as a band of tilted normals on a flat surface. The region's
  /// voxel normals, smoothed over its 26-neighbourhood (two passes), are projected on its tangent
  /// plane and cut in two by 1-D two-means of their component along the principal direction of
  /// these projections. The cut is made when the two sides' mean voxel normals are at least this
  /// many degrees apart, the smaller side's smoothed centroids lie on the larger side's plane fit
  /// (mean offset within tau(d): a bent or curved surface's sides do not), it is narrow (at least
  /// a third of its voxels touch the other side), each side is one piece of at least 30 voxels and
  /// voxel_min_segment_size points, and the border has at least 20 voxels. 0 turns it off; also off
  /// when voxel_split_step is 0. Default 0 (off): at 8 degrees it raises the tuning scenes' pure
  /// share (pooled 0.9484 -> 0.9529) but hardly the held-out scenes' (0.9326 -> 0.9337), and adds
  /// 2-21 segments per scene (docs/segmentation.md, step 2b; docs/results.md, "Session 7").
  /// In [0, 45].
  double voxel_split_tilt_deg = 0.0;
  /// Session 16, degrees (0 turns it off; also off when voxel_split_step is 0): the crease split.
  /// The growth's plane test (voxel_region_angle_deg) lets a region hold two faces that meet at a
  /// crease shallower than about 25 degrees (a sofa's reclined back cushions and the upright frame
  /// above and beside them). A region that the other partitions leave whole is cut by the
  /// three-class two-means of its smoothed voxel normals' tilt (the tilt band's values), at the
  /// one of its two cuts whose sides' mean voxel normals are further apart (regions of fewer than
  /// 90 voxels: the two-class cut). The cut is made when those mean normals are at least this many
  /// degrees apart; each side holds voxel_min_segment_size points and one to three pieces of at
  /// least 30 voxels (at most 5% of the voxels in smaller ones); at least 20 voxels of each side
  /// touch the other; the faces are flat rather than curved (beyond the normals' support from the
  /// border, no side's tilt changes by more than 0.3 of the two sides' difference, on the sides
  /// wide enough to tell, of which there must be one); and the smaller side is a face of its own,
  /// its smoothed centroids on average at least 0.5 tau(d) off the larger side's plane (a band of
  /// normals blurred by a crease next to the region lies on its face's plane).
  /// docs/segmentation.md, step 2b, "Crease split". In [0, 45].
  double voxel_split_crease_deg = 16.0;
  /// Session 8, metres (0 turns it off): slab edges, after the leftover merge. A top's own edge
  /// face (a table top's or a seat's, a few centimetres tall, flush with or a few millimetres proud
  /// of the drawer fronts or leg panel below it) shares their normals and is grown with them. So
  /// along a convex crease between a segment T whose plane near the crease faces up (within 25
  /// degrees of `up`) and reaches at least 7.5 cm behind the other's plane, and an adjacent segment
  /// R whose plane is at least 60 degrees from up, R's voxels that lie within this distance below
  /// T's local plane (at most half a voxel above it), reached from the crease through such voxels
  /// (the border voxels and ceil(this / voxel_size) more layers), join T. Then an R that would lose
  /// more than a quarter of its points to all its tops together loses none (it is a narrow face
  /// itself), and a top whose remaining claims exceed three times its own points takes none.
  /// Session 17: a top whose voxels span less than 30 cm along the crease (a sofa arm's top) takes
  /// no such band, only a stepped one (voxel_slab_band; with that off, nothing). Tuned
  /// on the tuning scenes (0.03 m; 0.045 was worse) and confirmed on the held-out ones, where no
  /// scene lost more than 0.0005 (docs/segmentation.md, step 6). In [0, 0.2).
  double voxel_slab_edge = 0.03;
  /// Session 13, metres (0 turns it off; no effect when voxel_slab_edge is 0, or at or below
  /// voxel_slab_edge): stepped bands, part of the slab edges. A top's front can be
  /// taller than voxel_slab_edge and stand proud of the face below it: a sofa's seat cushion
  /// fronts (7-12 cm tall in sim/, 1 cm proud of the frame), a desk top's edge over its drawers.
  /// For each crease the slab edges look at, R's voxels in the columns of the border (within a
  /// voxel, along the crease, of a border voxel) give a profile: offset along R's normal against
  /// height below T's plane (the voxels within a voxel of T's plane, mixed at the crease, left
  /// out). It is fitted as a tilted line plus a step at one height, from voxel_slab_edge down to
  /// this depth in half-voxel steps, with 6 cm of the profile below it and 8 voxels on each side;
  /// the best fit is taken when its step stands 4 mm to 2 cm proud and has a t statistic of at
  /// least 5 (until session 16 it also had to lie at least a voxel deeper than voxel_slab_edge).
  /// Then R's voxels in those columns above the step (within a voxel of it: those whose offset is
  /// nearer the upper level) join T instead of the plain band, and R keeps no band for being a
  /// narrow face (it goes on below the step); T's three-times cap still applies. 0.15 m: the tuning
  /// scenes' sofa cushions are at most 12 cm, and 0.20 m was worse there (docs/segmentation.md,
  /// step 6; docs/results.md, "Session 13"). In [0, 0.5).
  double voxel_slab_band = 0.15;
  /// Session 15, metres (0 turns it off): the stepped bands' profile leaves out R's voxels whose
  /// offset from R's plane near the crease (fitted to R's voxels within 4 layers of the border,
  /// about 6 cm: mostly the upper level) is more than this either way. A two-level face's levels
  /// are at most 2 cm apart, so such voxels are not on it (a face leaning against that plane by
  /// more than about 8 degrees would also lose its deepest voxels), and in a least-squares fit a
  /// few hundred of them can hide its step: in home 6 (sim/ seed 6) a row of 461 voxels just under
  /// the seat's crease lies 6.8 cm behind its sofa front on average, which made the best fit a
  /// step 5.4 cm the wrong way at 3 cm (refused) where the seat cushion's front stands 6-8 mm
  /// proud of the frame (fitted at 6.2 mm, t 8.9, without them). 0.03: home 6 0.8585 -> 0.9199;
  /// neutral on the tuning scenes (docs/results.md, "Session 15"). >= 0, finite.
  double voxel_slab_band_outlier = 0.03;
  /// Session 24, metres (0 turns it off; at most a voxel: off): front bands. A table top seen
  /// from a camera little above it (sim/'s Kinect stands 1.0-1.2 m high, the tops 0.68-0.76 m)
  /// shows its front edge face, a few centimetres tall and a few millimetres proud of the drawer
  /// fronts below, but hardly its upper face, so no top segment is there to take the edge (the
  /// slab edges and stepped bands above need one) and the growth joins the edge with the face
  /// below. After the texture cut-out and before the segment cap, every side segment (its plane
  /// within 15 degrees of vertical, at least twice voxel_min_segment_size points) whose upper
  /// edge is level over at least 30 cm gets the stepped bands' profile below that edge (offset
  /// along its plane against height, the edge's own row and voxels more than
  /// voxel_slab_band_outlier off the plane left out) and fit (a step 4 mm to 2 cm proud, t at
  /// least 5, with 6 cm of the face below it), from a voxel down to this depth; a best step at
  /// the deepest height it would try (this depth, in half-voxel steps) is taken for a deeper one
  /// (a sofa's seat cushion fronts) and refused (a profile ending sooner stops the fit higher,
  /// and a step at its last height is kept). The voxels above a step found, reached from the edge,
  /// become a segment of their own, kept apart from the rest by the cap, when they hold at least
  /// voxel_min_segment_size points and at most 35% of the segment's. 0.075 (tops' edges are at most
  /// 5 cm tall in sim/): chosen on seeds 1-84 over 0.06 (pooled pure share 0.953141 off, 0.954306
  /// at 0.06, 0.954759 at 0.075; docs/segmentation.md, step 5a; docs/results.md, "Session 24"). In
  /// [0, 0.5).
  double voxel_front_band = 0.075;
  /// Session 25, metres (0 turns it off): leg strips. A table's leg panels stand at the two ends
  /// of its drawers with their front edges (2-3.5 cm wide in sim/) a few millimetres behind the
  /// drawer fronts, so the growth joins them; below the drawers the legs go on. After the front
  /// bands and before the segment cap, every side segment (its plane within 15 degrees of
  /// vertical, at least 4 times voxel_min_segment_size points, 30 cm long) whose columns (one
  /// voxel wide along its horizontal direction) at an end reach lower than the median of its
  /// columns' lowest by more than this, over at most 8 cm and less than half the columns (up to
  /// two sparse end columns of under 200 points go with them), has those end columns cut off
  /// whole, one segment per end of at least voxel_min_segment_size points, kept apart from the
  /// rest by the cap, at most a third of the segment's points in all. 0.04: chosen on seeds 1-84
  /// (pooled pure share 0.954759 off, 0.955484 at 0.03, 0.955521 at 0.04; docs/segmentation.md,
  /// step 5a; docs/results.md, "Session 25"). In [0, 1).
  double voxel_leg_strip_drop = 0.04;
  /// Session 25, metres (0 turns it off; at most a voxel: off): leg strips that stand back. At an
  /// end of a side segment where voxel_leg_strip_drop cuts nothing (the legs end with the
  /// drawers, or above them), the offsets of its voxels behind the segment's plane near that end
  /// against their distance from it get the front bands' step fit (a step 4 mm to 2 cm, t at
  /// least 5, 6 cm of the face beyond it), from a voxel out to this distance; the end columns
  /// within a step found (a best step at the farthest distance tried is refused) are cut off as
  /// above, within the same 8 cm, half the columns and third of the points. 0.075: as the front
  /// bands (pooled pure share on seeds 1-84 0.955521 without, 0.957925 with; docs/segmentation.md,
  /// step 5a; docs/results.md, "Session 25"). In [0, 0.5).
  double voxel_leg_strip_recess = 0.075;
  /// Session 9: border points, after the leftover merge and before the slab edges. Segments are
  /// made of whole voxels, so a voxel that straddles a crease or a colour edge gives all its
  /// points to one side. With this on, each point of a voxel that has a neighbour of another
  /// segment goes to the candidate (its voxel's segment or an adjacent voxel's) of least cost: its
  /// squared distance to the candidate's local plane in units of tau(d) (the plane fit to the
  /// candidate's voxel centroids within two hops, the point's own voxel left out, as it is the
  /// mixed one; their mean voxel normal when they are fewer than 4 or lie on a line), plus
  /// voxel_border_colour_weight times its squared colour distance to the same voxels' mean colour
  /// in units of voxel_colour_distance (no colour term without RGB or with voxel_colour_distance
  /// 0). It leaves its voxel's segment only for a cost lower by more than voxel_border_keep (a
  /// hysteresis against the sensor's noise). A voxel with no other voxel of its own segment within
  /// two hops keeps its points. Only points move (voxel labels are unchanged), so a segment may
  /// end below voxel_min_segment_size or lose all its points (ids are numbered over the segments
  /// that keep points). The slab edges, which run next, give all the points of the voxels they
  /// move to the top (the plane test would undo that rule) and count points per voxel. Tuned on
  /// the simulated scenes of seeds 1-3 and 7-18, never 4-6 (docs/results.md, "Session 9").
  bool voxel_border_points = true;
  /// In [0, 100]; 0 uses the planes only.
  double voxel_border_colour_weight = 2.0;
  /// In [0, 100], in the cost's units.
  double voxel_border_keep = 0.5;
  /// Session 14, RGB units (0 turns it off; no effect on clouds without RGB): the colour split,
  /// after the leftover merge and before the segment cap. The growth's colour tests compare a
  /// voxel with the voxels it is reached from (a colour edge blurred over mixed voxels passes
  /// them), and the merges compare mean colours with wide limits (45 apart, 15 in chroma) so that
  /// one surface in light and in shade stays whole. So two things whose colours are 15-30 apart
  /// and that no geometry separates end in one segment: a foot rail flush under a desk's leg
  /// panel, a chair's frame around its back, a board on a wall of a nearby colour. Each segment of
  /// at least 60 voxels is cut in two by two-means of its voxels' mean colours (weighted by
  /// points) when the two sides' means are at least this far apart (Euclidean) and at least 3
  /// times the RMS scatter of the voxels about their side's mean (two colours, not one colour's
  /// texture); the voxels off their side's largest connected piece then go to the other side (at
  /// most 5% of the segment's voxels in all, or no cut), and each side must keep at least 30
  /// voxels and the run's minimum segment size in points (voxel_min_segment_size, or
  /// voxel_min_segment_size_under_cap under the cap), with the colour jumping across the border
  /// between the sides (the mean difference of adjacent voxels of the two sides, along the line
  /// between the means, at least 0.4 of the means' distance: an edge within a voxel or two, not a
  /// gradient of light, nor an edge blurred over several voxels, which the growth's tests
  /// already see). Each side is tested once more, so a segment ends in up to four pieces. No merge
  /// pass follows, and the segment cap never joins the sides again. It does not depend on the other
  /// colour tests: it also cuts what the leftover merge's surface and flush rules joined whatever
  /// their colours, and it is on when they are off (set it to 0 as well for a sensor whose colours
  /// are badly registered to its depth). 16: on the tuning scenes 10 and 13 were worse, 20 no
  /// better (docs/results.md, "Session 14"). >= 0, finite.
  double voxel_colour_split = 16.0;
  /// Session 15, the colour split's second test, in chroma: when the RGB two-means above finds no
  /// two colours (distance or scatter), the voxels' colours are taken without their brightness,
  /// as chroma scaled to a mid grey, (c - b) * 138 / (b + 10) for a colour c of brightness b (the
  /// mean of R, G, B; the 10 bounds the gain on dark colours), and the same two-means, tests and
  /// jump are made in these coordinates with this distance instead of voxel_colour_split, and with
  /// up to 10% of the segment's voxels off their side's largest piece (chroma is noisier than
  /// RGB). A grey board on a cream wall differs by 10 in RGB, less than the light's changes over
  /// the wall, but by 7 in chroma, which shading by a factor k changes only by k (b + 10) / (k b +
  /// 10) (1.3% for the cream at k = 1.3; more on dark colours, where a sharp shadow's edge can be
  /// cut). 5: 4 and 6 gave the same segments on the tuning scenes (the scatter and jump tests
  /// decide; docs/results.md, "Session 15"). 0 turns it off; off too when voxel_colour_split is 0.
  /// >= 0, finite.
  double voxel_colour_split_chroma = 5.0;
  /// Session 22, the texture cut-out, after the colour split: a patch of fine texture on a plain
  /// surface, whose voxels' mean colours match the surface's (a board's writing on a wall: voxels
  /// of ink and paper average to the wall's grey), is cut out of the surface's segment. A voxel's
  /// texture is the deviation of its points' brightness (mean of R, G, B) from the voxel's mean:
  /// its own from 7 points, else pooled over it and its neighbours in the segment. The textures of
  /// a segment's voxels are cut in two by two-means; the two means must be at least this far apart
  /// (0..255) and 3 times the scatter about them. The largest connected piece of the textured side
  /// with at least 30 voxels and 1,000 points is cut out when the rest keeps a large piece and at
  /// least 3 times the patch's points (texture over more of a thing is the thing's own) and the
  /// texture jumps across the border (at least 0.3 of the means' distance: not a texture that
  /// fades in). docs/segmentation.md, step 5a, and docs/results.md, "Session 22". 0 turns it off;
  /// no effect without RGB. >= 0, finite.
  double voxel_texture_split = 25.0;
  /// Session 10: the segment cap (0: none), after the leftover merge, the colour split and the
  /// texture cut-out, and before the border points
  /// and the slab edges (which only move points and voxels between existing segments, so the
  /// count cannot grow after it). While more than this many segments hold voxels, the join of
  /// least risk is made: the risk of a joining b is the share of b's own points that all the
  /// cap's joins into b would make, a's included (at most that much of b's purity is at stake).
  /// b touches a (one voxel pair is enough), or lies within 6 cm of it (searched from the
  /// segments of fewer than 5,000 points; a segment that takes joins keeps its pieces' links)
  /// where a continues b's surface and their mean colours pass the merge pass's limits (a piece of
  /// a wall cut off by an occlusion); never the two sides of a split (voxel_split_step) or of a
  /// colour split (voxel_colour_split), so even a hard cap can be missed. 120: the
  /// paper's fused scenes had about 50 segments, and the inference's cost grows with segments and
  /// edges.
  int voxel_max_segments = 120;
  /// ... but no join of risk above this is made (0: no join by risk), so the cap is missed
  /// rather than a segment spoiled, unless the last resort (below) takes over. 0.02 (as
  /// voxel_leftover_ratio's 1/50). With no limit (infinity: a hard cap) the cap held on every
  /// simulated scene, but cost a held-out scene 0.042 of pure share and a tuning scene 0.012, by
  /// tipping segments that were already a few percent impure (docs/results.md, "Session 10").
  /// >= 0.
  double voxel_max_segments_risk = 0.02;
  /// The last resort of the segment cap: when the joins within voxel_max_segments_risk leave
  /// more than voxel_max_segments segments, the cheapest joins among the same candidates are
  /// made until the cap holds. The cost of a join is the points of the two segments together
  /// (what a join of two different things would take out of pure segments), weighted 4 when
  /// their mean colours fail the merge pass's limits, 4 when their mean normals are more than
  /// voxel_local_angle_deg apart, 7 for both (else 1): small pieces go first, to neighbours
  /// that look like them, rather than a piece into a big segment that it tips below purity.
  /// The run under the cap (voxel_min_segment_size_under_cap) never uses it: over the cap, the
  /// run at voxel_min_segment_size stands, with it. A segment with no candidate still stays, so
  /// the cap can be missed. On (docs/results.md, "Session 20": every simulated scene within 120
  /// at a cost of 0.0007 of the tuning scenes' pure share); false: the cap is missed instead.
  bool voxel_max_segments_last_resort = true;
  /// The world's up direction (voxel_slab_edge): +z, as in the simulator, the Cornell scenes and
  /// the usual robot map frame (REP 103). Set it for clouds in a camera frame (-y for an upright
  /// camera's optical frame). Any vector with finite components and a non-zero norm (normalized
  /// when used).
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();

  /// The paper's rule everywhere (method points): the defaults above without the voxel method.
  static SegmentationParams paper() {
    SegmentationParams p;
    p.method = GrowthMethod::points;
    return p;
  }
  /// The fused-scene settings (method voxels), whatever the cloud.
  static SegmentationParams fused_scene() {
    SegmentationParams p;
    p.method = GrowthMethod::voxels;
    return p;
  }
};

/// Throws InvalidArgument naming the field when a parameter is out of range.
void validate(const SegmentationParams& params);

/// A segment id per point plus what the segmentation computed on the way.
struct Segmentation {
  std::vector<std::int32_t> segment;  ///< per point: 0..num_segments-1, kNone for invalid points
  int num_segments = 0;               ///< ids are ordered by decreasing size (ties: first point)
  std::vector<int> segment_size;      ///< points per segment
  /// Per point, unit, towards its camera (voxels method: the voxel's normal, towards the mean
  /// direction to the cameras of the voxel's points); NaN if invalid.
  std::vector<Eigen::Vector3f> normal;
  std::vector<float> curvature;    ///< per point, lambda_min / sum(lambda); NaN if invalid
  std::size_t valid_points = 0;    ///< points with finite xyz
  std::size_t merged_points = 0;   ///< points of small segments merged into large ones
  std::size_t dropped_points = 0;  ///< valid points left without a segment (kNone)
  bool organized_path = false;     ///< the image-neighbourhood fast path was used
  GrowthMethod method = GrowthMethod::points;  ///< the method that ran (never automatic)
  std::size_t voxels = 0;                      ///< voxel method: occupied voxels
  /// The minimum segment size the result was made at: the points method's min_segment_size; the
  /// voxel method's voxel_min_segment_size_under_cap when that run ended within
  /// voxel_max_segments, else voxel_min_segment_size.
  int min_segment_size = 0;
  /// Per segment: the rank at which region growing created it (0 first). Segments that were
  /// kept although small keep their rank; used by tests of the growth rule.
  std::vector<int> growth_rank;
};

/// The camera position of point p (world frame): the translation of Scene::views[view[p]].pose
/// when the scene has per-point views (and view[p] != kNone); otherwise Scene::sensor_origin
/// (a PCD file's VIEWPOINT, or the origin).
Eigen::Vector3d camera_of_point(const Scene& scene, std::size_t p);

/// True when segment_scene would take the organized fast path: organized, and every point has
/// the same view (points with view kNone aside), or there are no per-point views.
bool is_organized_single_view(const Scene& scene);

/// The method segment_scene runs for this scene and params (points or voxels).
GrowthMethod resolve_method(const Scene& scene, const SegmentationParams& params);

/// Normals and curvature only (the same estimator segment_scene uses): organized single-view
/// frames by an image window, other clouds by a ball of neighbours (points) or the voxel
/// centroids' PCA (voxels; every point gets its voxel's normal). NaN for invalid points.
void estimate_normals(const Scene& scene, const SegmentationParams& params,
                      std::vector<Eigen::Vector3f>& normal, std::vector<float>& curvature);

/// Segments the scene. Throws EmptyCloudError for an empty or all-NaN cloud, InvalidArgument for
/// an inconsistent scene or bad parameters. Deterministic for a given seed.
Segmentation segment_scene(const Scene& scene, const SegmentationParams& params = {});

}  // namespace scenelab

#include "scenelab/segmentation/detail/segmentation_impl.hpp"
