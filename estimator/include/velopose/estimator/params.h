#pragma once
// Parameters of the paper's estimator: one struct per component, defaults and units in comments.
// Validate() names the broken field and its bound, so the CLI can print it and exit 2.

#include <string>
#include <vector>

namespace velopose::estimator {

// The likelihood-field vehicle measurement model (Section III-A, Eq. 1-4).
// Regions in the vehicle frame: R0 the visible length side, R1 the visible width side (bands of
// width Delta along those edges), R2 the inside, R3 a band of width `outside_band` around the box.
// The values of c0..c3, sigma and the band placement are not given by the paper:
// docs/estimator.md says what was chosen and why.
struct LikelihoodFieldParams {
  double length = 4.8;          // L [m], fixed model length (paper: 4.8)
  double width = 1.8;           // W [m], fixed model width (paper: 1.8)
  double visible_band = 0.4;    // Delta [m], band width for the straddle and balanced placements
                                // (paper: 0.4); the outside placement derives its own width
  double outside_band = 1.0;    // [m], width of the outside region R3 around the box (paper: 1 m)
  double sigma = 0.10;          // [m], std. dev. of each point's 2D Gaussian (Eq. 1)
  double c_length_side = 1.0;   // c0, weight of R0 (> 0)
  double c_width_side = 1.0;    // c1, weight of R1 (> 0)
  double c_inside = 0.3;        // c2, weight of R2 (>= 0, < c0 and c1)
  double c_outside = -2.0;      // c3, weight of R3 (< 0)
  // [m], R3 starts this far beyond the *hidden* edges (weight 0 in between). Points seen over
  // the box (its roof) reach right up to the hidden edges; with R3 adjacent, the Gaussian of
  // Eq. 1 spills c3 onto them and pushes the box away from the sensor (measured: 8 cm at 5 m).
  // About 2.5 sigma removes that push. 0 = R3 adjacent to every edge, as the paper draws it.
  double hidden_edge_gap = 0.25;
  // Where each visible band lies across its edge (docs/estimator.md shows the measurements):
  //  kOutside  (default) the band is [edge, edge + a_o] with a_o = sqrt(2 sigma^2
  //            ln((c - c3) / (c - c2))) (0.171 m at the defaults): the model's optimum sits on
  //            the edge (d/du [(c - c2) Phi(u) + (c3 - c) Phi(u - a_o)] = 0 at u = 0), and points
  //            inside the box (roofs, bonnets) score c2 whether or not a side is visible, so
  //            they neither pull the box away from the sensor nor reward switching a side on.
  //  kBalanced a_i + a_o = Delta with a_o^2 = a_i^2 + 2 sigma^2 ln((c - c3) / (c - c2)): also
  //            unbiased for points on the edge, but the inner part rewards interior points.
  //  kStraddle a_i = a_o = Delta / 2, as Fig. 2 draws it: biased towards the sensor by
  //            sigma^2 ln((c - c3) / (c - c2)) / Delta (3.6 cm at the defaults).
  enum class BandPlacement { kOutside, kBalanced, kStraddle };
  BandPlacement band_placement = BandPlacement::kOutside;
  // alpha of Eq. 3 multiplies every point's sum of integrals. 0 = the paper's normalisation
  // alpha = 1 / sqrt(sum_k c_k^2 |R_k|), computed for the real (not inflated) model.
  double alpha = 0.0;
  // The vehicle the model stands for has a raked front (bonnet, windscreen, the roof a quarter
  // of its length back: a delivery van), so the front check applies (FrontCheckParams).
  // lfm-sized sets it from each size class's `raked_front`, lfm-given-size from the class
  // nearest to the given size; `lfm`'s car has it off, as the paper's box.
  bool raked_front = false;

  bool Validate(std::string* error) const;
};

// The Scaling Series search (Section III-C, Algorithm 1).
// How a precomputed likelihood field (likelihood_field_model.h) is read between its nodes.
enum class FieldLookup { kBilinear, kNearest };

struct ScalingSeriesParams {
  // M, particles drawn per neighbourhood (paper: 20). With the cap below, 32 x 8 keeps the
  // accuracy of the paper's 20 with 30 neighbourhoods at under half the poses (results.md, "A
  // crowded frame on one core").
  int particles_per_neighbourhood = 32;
  int iterations = 8;                    // N, annealing iterations (paper: 8)
  double initial_inflation = 1.0;        // w [m] at the first iteration (Algorithm 1, line 2)
  double initial_yaw_radius = 1.5707963267948966;  // theta [rad] of V0 (line 2: pi/2)
  double zoom = 0.7071067811865476;      // factor applied to w and theta each iteration (1/sqrt 2)
  // Pruning (line 6): particles whose normalised weight is below prune_ratio x the best weight
  // are dropped.
  double prune_ratio = 0.01;
  // Cap on the neighbourhoods kept after pruning (line 7): the best `max_neighbourhoods` survive.
  // Bounds the cost of an iteration to max_neighbourhoods x M particles.
  int max_neighbourhoods = 8;
  // Draw attempts per particle in the rejection sampler before a neighbourhood is left short.
  int max_draw_attempts = 50;
  // A short compass search on the real model from the best particle (line 12), in evaluations.
  // 0 = the paper's algorithm without refinement.
  int refine_evaluations = 120;
  double refine_step_xy = 0.04;   // [m], first compass step in x and y
  double refine_step_yaw = 0.02;  // [rad], first compass step in yaw

  bool Validate(std::string* error) const;
};

// Petrovskaya and Thrun's measurement model (method `petrovskaya`; RSS 2008, Section IV-B, and
// Petrovskaya's thesis, Stanford 2011, Ch. 4), as the paper compared against it: detection only,
// a fixed-size rectangle scored by the rays of the virtual scan (virtual_scan.h). For a ray
// whose bearing crosses the box, with r the range the box predicts (its nearest visible side)
// and z the measured range, the ray costs
//   cost_occluded  when z < r - surface_band - free_band   (something in front hides the car)
//   cost_free      when z < r - surface_band               (a return in the free space the car
//                                                            clears around itself)
//   cost_surface   when |z - r| <= surface_band            (the ray ends on the car)
//   cost_through   when z > r + surface_band or no return  (the ray passes through the car)
// and log p(Z | X) = -sum of the costs of the rays within the box's angular extent (others are
// ignored). Defaults: costs 0 : 1 : 2 : 1.6 (surface : occluded : free : through) as in the
// RBSSPF vehicle tracker of Autoware 1.x (rbsspfvehicletracker.cuh), a +-0.1 m surface band
// (that code: 0.2-0.4 m margins; the S2's noise is 2 cm), the 1 m free band of the paper's R3.
struct PetrovskayaParams {
  double length = 4.8;         // [m], fixed model length (as the LFM)
  double width = 1.8;          // [m], fixed model width
  double surface_band = 0.10;  // [m], half-width of the surface region around the predicted range
  double free_band = 1.0;      // [m], depth of the free-space region in front of the surface band
  double cost_surface = 0.0;
  double cost_occluded = 1.0;
  double cost_free = 2.0;
  double cost_through = 1.6;
  // Annealing (the Scaling Series' relaxed levels): at inflation w the surface band widens to
  // surface_band + w and the log-likelihood is scaled by surface_band / (surface_band + w), as a
  // Gaussian's log-density flattens when its sigma grows.
  // A virtual-scan ray counts as on the vehicle when its return is within this distance [m] of
  // one of the cluster's points in the same bin; a vehicle with fewer than min_rays such rays is
  // Status::kNotVisible.
  double ray_match_tolerance = 0.05;
  int min_rays = 1;
  // Its Scaling Series: EstimatorParams::search with these two in place of the likelihood
  // field's. The ray model's likelihood is a staircase of costs, flat across most small moves, and
  // the field's 32 particles in up to 8 neighbourhoods lose its mode (a car broadside at 10 m
  // placed 2 m off for one seed in twelve, `Estimators.PetrovskayaCannotSeeAVanHiddenInTheTopViewTheLfmCan`);
  // the paper's M = 20 in up to 30 neighbourhoods keep the rival as strong as before.
  int particles_per_neighbourhood = 20;
  int max_neighbourhoods = 30;

  bool Validate(std::string* error) const;
};

// Search-based L-shape fitting (method `lshape`): X. Zhang, W. Xu, C. Dong, J. Dolan,
// "Efficient L-Shape Fitting for Vehicle Detection Using Laser Scanners", IEEE IV 2017,
// Algorithm 1-4: the heading is swept over [0, pi/2), each candidate scored by a criterion on
// the points projected onto the ground plane and the two edge directions, the best one's
// rectangle fitted; then (beyond the paper) a golden-section refinement between the best
// heading's neighbours of the sweep.
struct LShapeParams {
  enum class Criterion {
    kVariance,   // Algorithm 4, the one Zhang et al. recommend (the best of the three in their
                 // experiments): minus the variances of the distances to the nearer edge, each
                 // point assigned to the edge it is closer to
    kArea,       // Algorithm 2: minus the bounding rectangle's area
    kCloseness,  // Algorithm 3: sum over points of 1 / max(distance to nearer edge, d0)
  };
  Criterion criterion = Criterion::kVariance;
  // Which of an axis's two parallel edges a point's distance is taken to (closeness, variance):
  //  kPerPoint (default) the nearer one for each point, as the public implementations do
  //            (PythonRobotics' rectangle_fitting.py, Autoware's shape_estimation): points
  //            over the box (roofs, bonnets) near its far edge then count as close to it;
  //  kPerAxis  the one nearer the points as a whole (Algorithms 3 and 4 as printed: argmin of
  //            the L2 norm of the distance vector), the same edge for every point.
  enum class Edges { kPerPoint, kPerAxis };
  Edges edges = Edges::kPerPoint;
  double angle_step_deg = 1.0;  // [deg], the sweep's step (Zhang et al.: delta = 1 degree)
  double closeness_d0 = 0.01;   // [m], the closeness criterion's floor d0 (Zhang et al.: 0.01 m)
  // After the sweep, a golden-section search for the criterion's maximum within one step either
  // side of the sweep's best heading, down to refine_tolerance_deg [deg] (about 12 more
  // headings at the defaults); the best heading scored anywhere is kept. false = the sweep
  // alone, the paper's and the public implementations' resolution.
  bool refine = true;
  double refine_tolerance_deg = 0.01;
  // [deg], Zhang et al. fit a 2D laser scan, one return per bearing on the vehicle's outline; a
  // 3D scan's cluster also holds its roof, bonnet, glass and far-side returns, all inside the
  // outline in the ground projection. The heading is fitted to the nearest point per bearing bin
  // of this width (OutlinePoints); the rectangle then holds every point. 0 = every point.
  double outline_bin_deg = 0.1;
  // An outline of fewer points than this (a far or end-on car: 30-40 points in all) holds too
  // little of the vehicle to fit; then every point is fitted, the roof's depth included. In
  // [3, 1e6].
  int outline_min_points = 40;

  bool Validate(std::string* error) const;
};

// A vehicle class's plausible footprint for method `lshape-corrected` [m].
struct SizePriorClass {
  std::string name;
  double min_length, max_length, default_length;
  double min_width, max_width, default_width;
};

// Method `lshape-corrected`: the L-shape fit, then a size prior per vehicle class in the manner
// of Autoware's shape_estimation corrector (our own rule; docs/estimator.md). An L-shape fit
// sizes the box by the points it sees, so a car seen end-on or far away gives a box of about
// its width by a few centimetres, whose longer side (the face seen) `lshape` calls the length:
// turned across. The correction:
//  1. the classes are tried in order, each that admits the fitted box (longer side within its
//     max_length, shorter within its max_width), until one tells the axes apart:
//  2. a side within the class's length band, the other within its width maximum, is the length;
//     a side between the bands beside a face at least the class's minimum width (two faces seen,
//     a corner) is part of the length, cut short by an occluder or the cluster's edge; with both
//     sides within the width maximum (no side as long as a length: the vehicle seen by its end,
//     or by a corner from far) the length is the axis more along the line of sight, behind the
//     face seen; a side between the bands with little depth beside it leaves it to the next class
//     (a bus's 2.55 m rear is no car's width, but a truck's); when no class tells, the fit stands;
//  3. a side shorter than its role's default grows to the default, away from the sensor (the
//     side with the points stays where it is), and the yaw is along the length.
// Bands are inclusive; each class needs 0 < min <= default <= max and its width maximum below
// its length minimum. Defaults: the bands of Autoware's CarCorrector, TruckCorrector and
// BusCorrector (car 1.2-2.5 x 3.0-5.8 m), default sizes the bands' middles (Autoware's, and its
// 7 m bus).
struct SizePriorParams {
  std::vector<SizePriorClass> classes{{"car", 3.0, 5.8, 4.4, 1.2, 2.5, 1.85},
                                      {"truck", 4.0, 7.9, 5.95, 1.5, 3.2, 2.35},
                                      {"bus", 5.0, 17.0, 7.0, 2.0, 3.2, 2.6}};

  bool Validate(std::string* error) const;
};

// Method `lshape-corrected`, after the size prior (beyond Autoware's corrector, which keeps the
// fit's heading): the heading refitted to the two faces the sensor sees, on the points the
// L-shape fit took (the outline, or every point where the outline is short). The variance
// criterion weighs the spread of each edge's distances, which a rounded rear, a grazing glimpse
// of a side or a few returns from inside the vehicle tilt by 5-30 degrees on real cars; this
// counts the points on the faces. At each heading within yaw_span_deg of the corrected yaw (in
// yaw_step_deg steps, then a golden-section search between the best one's neighbours down to
// refine_tolerance_deg), the face of each axis that faces the sensor starts at the nearest point
// along it and moves, face_iterations times at most, to the mean depth of the points within
// face_band of it and nearer it than the other face (a mirror or a stray return in front of a
// face is left behind); the score is sum_i max(0, 1 - (d_i / face_band)^2), d_i the distance of
// point i to the nearer face. The best heading wins (of equal scores the first, from the
// corrected yaw outwards); the box is then the rectangle at that heading that holds every point,
// grown from its visible faces away from the sensor to the class's default size where smaller.
struct FaceFitParams {
  bool enabled = true;                // false: the size prior's box as it comes
  double yaw_span_deg = 15.0;         // [deg], in (0, 45]
  double yaw_step_deg = 0.25;         // [deg], in [0.01, yaw_span_deg]
  double refine_tolerance_deg = 0.01; // [deg], in [1e-4, yaw_step_deg]
  double face_band = 0.2;             // [m], in [0.01, 2]: the kernel's half-width
  int face_iterations = 10;           // in [0, 100]; 0 keeps each face at its nearest point
  // A cluster of fewer points keeps the size prior's box: on the crossroads' far cars of 10-29
  // points the fit moved more headings out of 5 degrees than into them (21 against 12). In [3, 1e6].
  int min_points = 30;

  bool Validate(std::string* error) const;
};

// Beyond the paper: the likelihood field scores only the points there are, so a car seen end-on
// (one face, a line of points) fits as well turned 90 degrees, its long side along the face
// (measured: 13 of 864 synthetic views; the mean orientation error of the open-square run
// doubles). After the search, the estimator searches again around the best pose turned by
// 90 degrees; when the two explain the points about equally (mean point score within `margin`),
// the virtual scan decides: the turned box's extra length lies where rays pass through or stop
// short (Petrovskaya and Thrun's ray costs, PetrovskayaParams), the right one's is hidden
// behind its own face. Without a virtual scan, or with no ray near the box (a vehicle hidden in
// the top view), the first answer stands.
struct FlipCheckParams {
  bool enabled = true;
  double margin = 0.1;                    // mean point score (c units) that counts as a tie
  double yaw_radius = 0.39269908169872414;  // [rad], yaw radius of the second search (pi/8)

  bool Validate(std::string* error) const;
};

// Beyond the paper: the likelihood field cannot place a vehicle whose points cover only part of a
// side, the rest hidden behind an occluder: every shift along the side that keeps the points on
// it scores the same (a 10 m truck of which the last 2.5 m are seen lands 3.75 m off). After the
// search and the flip check, when the scan context has the range image (ScanContext::range_image)
// and its ground, and rays see through the box (range_image.h), the box is shifted along and
// across its axes in `step`s up to its length and width; of the shifts whose mean point
// score is within `margin` of the search's, the one fewest rays see through wins, the smallest
// shift on a tie. The box is taken to fill heights from `height_margin` above the ground to
// `height_margin` below the cluster's highest point: the range image's ring elevations ignore
// each laser's offset from the origin (up to ~0.2 m on the HDL-64E), and real bodies have a gap
// underneath.
struct SeeThroughParams {
  bool enabled = true;
  double step = 0.1;             // [m]
  double margin = 0.02;          // mean point score (c units), as FlipCheckParams::margin
  double height_margin = 0.3;    // [m]
  double range_tolerance = 0.3;  // [m], a return this close to the box counts as on it
  bool empty_rays = true;        // a firing without a return counts as a ray through the box

  bool Validate(std::string* error) const;
};

// Beyond the paper: a delivery van seen from the front over the cars ahead shows its roof and
// upper sides from a quarter of its length back (its bonnet hidden, its raked windscreen glass
// that returns few rays): the likelihood field puts the box's end at the roof's leading edge,
// 0.6-1.4 m short of the real front. After the search and the see-through check, for a model
// with LikelihoodFieldParams::raked_front, when the scan has a range image and the cluster its
// ground: the rays of the range image that cross the seen end's slab (`depth` deep behind the
// cluster's frontmost point along the box, the box's width less `inset` on each side) at the
// windscreen's heights (windscreen_height of the cluster's height above the ground, up to
// `top_margin` below its highest point) are counted. Where at least `min_rays` of them, and
// `ratio` times (the cluster's points there + 1), pass through the slab or return nothing
// (glass), the end is a windscreen, not a wall: the box is moved towards the seen end so that
// its front is where the cluster's points put it on the raked profile below, the most forward
// of (point along the box + set_back(point's height)). A wall (a van's rear doors) returns
// the rays on the slab and the box stays. The profile, as fractions of the cluster's height
// above the ground and of the length back from the front, is the shaped van's (sim/body.cpp,
// a Sprinter-class van): the front face up to face_height, the bonnet rising to bonnet_height
// at bonnet_from, the windscreen from windscreen_height at windscreen_from up to roof_height at
// roof_from; linear in between, roof_from above. The estimate keeps the search's score.
struct FrontCheckParams {
  bool enabled = true;
  double depth = 0.4;            // [m]
  double inset = 0.2;            // [m]
  double top_margin = 0.2;       // [m]
  double range_tolerance = 0.3;  // [m], a return this close behind the slab counts as on it
  int min_rays = 3;
  double ratio = 2.0;
  double min_shift = 0.1;        // [m], smaller moves are not made
  double face_height = 0.40;
  double bonnet_height = 0.44, bonnet_from = 0.03;
  double windscreen_height = 0.48, windscreen_from = 0.12;
  double roof_height = 0.95, roof_from = 0.26;

  // How far behind the front [fraction of the length] the raked profile lies at `height`
  // [fraction of the vehicle's height above the ground].
  double SetBack(double height) const;
  bool Validate(std::string* error) const;
};

// A vehicle size class for method `lfm-sized` (the paper's model and search run once per class).
struct SizeClass {
  std::string name;
  double length;      // [m]
  double width;       // [m]
  double min_height;  // [m], the lowest vehicle of the class
  double max_height;  // [m], the tallest vehicle of the class
  // Told from the others by its height alone (a small van has a car's footprint seen end-on):
  // considered only where the scan gives the height (Cluster::ground_z known).
  bool needs_height = false;
  // Its front is raked (FrontCheckParams): the class's model runs the front check.
  bool raked_front = false;
};

// Method `lfm-sized`: the paper keeps L x W fixed (4.8 x 1.8 m) and says it fails on buses
// (Fig. 7). This runs its model and search once per class and keeps the smallest class whose
// mean point score (Eq. 2's sum over points, per point, without alpha) is within `margin` of the
// best class's. A box larger than the vehicle explains its points as well as the right one (the
// likelihood field has no evidence for missing points), a smaller one leaves points in the
// outside region R3: so the smallest box that explains the points is the answer. When the
// cluster's ground is known (Cluster::ground_z), the height rules out classes first: occluders
// hide bottoms, not tops (a truck seen over a car shows only part of its length, but all of its
// height), so classes lower than the highest point go. Above, the scan bounds the height where it
// can: with a range image (Cluster::range_image), the next ring up passed over the highest point
// at a known height (unless something nearer stopped it); without one, the highest point counts
// as the top when it lies below the top of the field of view. A top above the field of view is
// only a lower bound. Classes whose height band misses [top - tolerance, bound + tolerance] go;
// of the rest within `margin`, the one of highest P(height in that interval | class) /
// (length * width) is kept (heights uniform in each band; the area stands for the likelihood
// field's preference for the smallest box that explains the points). So a truck whose top the
// field of view cuts at 2.7 m is not taken for a van (P = 0.25 against 0.97 at 2.3 times the
// area), a van cut at 2.1 m stays a van, and a bus seen end-on, of which only the front shows,
// is told from a truck by the front's height (tests/test_size_classes.cpp).
struct SizeClassParams {
  // Typical European dimensions: small car (VW Polo class), the paper's car, a car-derived van
  // or compact MPV (Caddy, Kangoo, Berlingo class: 4.3-4.5 x 1.8 m, 1.8-2.0 m tall; KITTI labels
  // them Van), a delivery van (Sprinter class), a rigid truck, a 12 m city bus at the 2.55 m EU
  // width limit; heights are generous bounds of each class (roof boxes aside); 12 m city buses
  // are 2.9-3.4 m tall (Citaro 3.12 m, 3.37 m with gas tanks on the roof; double-deckers are
  // another class).
  std::vector<SizeClass> classes{{"small_car", 4.0, 1.7, 1.2, 1.65},
                                 {"car", 4.8, 1.8, 1.2, 1.8},
                                 {"small_van", 4.4, 1.8, 1.6, 2.0, true},
                                 {"van", 5.5, 2.0, 1.8, 2.8, false, true},
                                 {"truck", 10.0, 2.5, 2.5, 4.0},
                                 {"bus", 12.0, 2.55, 2.8, 3.5}};
  double margin = 0.03;  // mean point score (c units: c0 = 1 on a visible side, c3 = -2 outside)
  // The first `shared_iterations` relaxed iterations of Algorithm 1 run once per vehicle, with
  // the model of the middle candidate class by area; each class goes on from there, its
  // neighbourhoods moved to keep the visible sides in place (a class longer or wider than the
  // middle one grows away from the sensor). The relaxed models' bands are inflated by 1 m, then
  // 0.71, 0.5, 0.35, 0.25 and 0.18 m, about as much as the candidates' sizes differ, so they
  // rank the particles alike. 0 = every class searched from its own start.
  int shared_iterations = 6;
  double height_tolerance = 0.15;  // [m], range noise and roof racks
  // [deg], the top of the sensor's field of view (HDL-64E S2: +2 degrees) and how close to it a
  // point must be to count as cut off by it.
  double max_elevation_deg = 2.0;
  double elevation_margin_deg = 0.5;
  // [m], with a range image (Cluster::range_image): the ray of the next ring above the highest
  // point bounds the height unless it returned more than this short of that point.
  double range_tolerance = 0.3;

  bool Validate(std::string* error) const;
};

// Beyond the paper, its future work: the tracker of tracker.h (methods `track:METHOD`, METHOD
// its birth method), one particle filter per track.
struct TrackerParams {
  std::string birth_method = "lfm-sized";  // the per-frame method that places a new track
  int particles = 400;                     // per track
  // The CTRV model's noise per second: speed [m/s^2], yaw rate [rad/s^2]; and the jitter added
  // to each particle's position [m] and heading [rad] per frame (roughening).
  double accel_sigma = 3.0;
  double yaw_accel_sigma = 0.5;
  double position_jitter = 0.05;
  double heading_jitter = 0.01;
  double max_speed = 25.0;      // [m/s], a new track's speeds are drawn in [0, max_speed], and kept in it
  double max_yaw_rate = 1.0;    // [rad/s], |yaw rate| is clamped to it
  // A particle's weight is exp(effective_points x its mean point score over the best particle's,
  // in c units): the field's log-likelihood tempered so that the filter keeps a spread.
  double effective_points = 20.0;
  // A cluster is a track's when its centroid lies within `gate` [m] of the track's predicted box
  // (the nearest pairs first: the distance from the box, a tenth of that from its centre).
  double gate = 2.0;
  int confirm_hits = 3;         // hits that confirm a tentative track (a miss ends it)
  // A cluster with fewer points updates a track but starts none (a far or hidden vehicle's few
  // points keep its track alive; a track is born from a view the birth method can place); it
  // must lie within 0.5 m of the track's box (not `gate`).
  int min_birth_points = 10;
  double max_coast = 1.0;       // [s], a confirmed track without a cluster for longer ends
  // The heading's sign is known when this share of the particles' weight lies within 90 degrees
  // of the best particle's heading and the track's speed has reached `moving_speed` [m/s].
  double sign_share = 0.95;
  double moving_speed = 1.0;
  // The pose a track reports: Algorithm 1's search around the particles' mean (the last
  // `local_iterations` of its annealing levels, V0 of twice the particles' spread, at least
  // `local_radius` [m] and at most half the length, and pi/8 in yaw), then the see-through check;
  // the particles move with the check's shift. 0 iterations = the particles' mean as it is.
  int local_iterations = 4;
  double local_radius = 0.3;
  // The size: the birth method's (its class for lfm-sized), asked again at the track's 3rd and
  // 6th hit and then every `resize_every` hits (a vehicle seen nearer shows more of itself);
  // when it answers another size within 20 degrees of the track's axis, the track takes that
  // size and that pose's centre. 0 = the birth's size for good.
  int resize_every = 10;
  // The length then grows past the class's, by up to `max_length_growth` [m], to the third
  // longest extent along the track's axis of its clusters' points over its hits (each without
  // its outermost point at either end; floored to 0.1 m): a side seen whole says how long the
  // vehicle is at least (the classes' lengths are typical, a car may be half a metre longer).
  // The box grows away from the sensor, and the next update's search places it. 0 = the class's.
  double max_length_growth = 0.5;
  // When the reported pose's see-through or front check moves the box, the particles move with
  // it; a move back against a particle's heading says the particle ran ahead of the vehicle, and
  // its speed loses that move over max(the time since the last hit, shift_speed_time) [s] (a
  // standing truck whose far end the check keeps pulling back otherwise "drives" at max_speed).
  // 0 moves the positions only.
  double shift_speed_time = 1.0;
  // The points of a cluster with firing times are brought to one instant, their mean, before a
  // track's update: each moved by the sensor's motion between its firing and then, and, once the
  // track is confirmed and knows its heading, by the track's velocity over that time (a car at
  // 15 m/s is smeared 1.5 m where the spin starts and ends across it).
  bool compensate_spin = true;
  // A particle either drives (CTRV) or stands (speed and yaw rate 0, no noise on them): a
  // standing vehicle's particles would otherwise random-walk in speed where the field cannot see
  // motion along a side. A driving particle slower than `stop_speed` [m/s] stops at `stop_rate`
  // [1/s]; a standing one starts at `start_rate` [1/s] with a speed of the accel noise's draw.
  // A new track's particles stand in `birth_standing` of them. With stop_rate and birth_standing
  // 0 (the defaults) only a track born again where its cluster's centroid stood has standing
  // particles: the reported velocity is the reported positions' (velocity_window), and
  // `velopose track` finds fewer of the real sequence's labelled cars with them (docs/results.md,
  // "Tracking").
  double stop_speed = 1.0;
  double stop_rate = 0.0;
  double start_rate = 0.5;
  double birth_standing = 0.0;
  // A cluster no track took, whose centroid lies within `reacquire_gate` [m] of where a track
  // that missed this frame saw its last cluster's centroid (moved on by that centroid's velocity
  // between its last two hits), is that track's vehicle: the track is born again on it with its
  // id (its particles ran off the vehicle), the speeds drawn about the velocity of a line through
  // its positions after its updates of the last `reacquire_time` [s] (the centroid's with fewer than 3).
  // Only within `reacquire_time` of the track's last hit. 0 gate = off.
  double reacquire_gate = 1.5;
  double reacquire_time = 0.5;
  // A confirmed track whose coast ended (max_coast) is kept out of sight, neither reported nor
  // updated, until `lost_time` [s] after its last hit: a cluster no live track took or
  // reacquired, lying within reacquire_gate + `lost_gate_growth` [m/s] x the time since that hit
  // of where its last cluster's centroid would be by now (moved on by its reported motion, else
  // its centroid's velocity), is that track's vehicle out of hiding, and the track is born again
  // on it with its id. 0 (the default) = a track ends with its coast: `lost_time: 3` halves the
  // crowded crossroads' identity switches on one traffic seed and saves a third over four, but
  // costs moving headings and velocity there, and `velopose track` finds a little fewer of the
  // real sequence's labelled cars (docs/results.md, "Tracking").
  double lost_time = 0.0;
  double lost_gate_growth = 2.0;
  // A track whose box, after its update, leaves its cluster's centroid more than `reseed_margin`
  // [m] outside is born again on that cluster (with its id), and so is one whose particles'
  // mean lies more than `lag_margin` [m] from the pose it reports (the particles drive behind
  // the vehicle, or away from it, and the search alone keeps up). 0 = off.
  double reseed_margin = 0.5;
  double lag_margin = 1.0;
  // The velocity a track reports: the motion of its reported positions over the last
  // `velocity_window` [s], per axis the median of the velocities between every two of them (a
  // Theil-Sen slope: a per-frame pose's jump along the vehicle's axis moves it little), once 4 or
  // more span 0.3 s; the particles' mean until then, and always with 0. Where that motion reaches
  // `moving_speed` within 30 degrees of the box's axis it also gives the heading's sign. The
  // particles keep their own speeds (the motion model, the spin's compensation, a birth again).
  // From 2 m/s on, that slope (the velocity about the positions' median time) is carried to the
  // newest position by the acceleration along the motion that the positions give (per two pairs
  // 0.3 s or more apart, their speeds' change over the time between them; the median of those),
  // bounded by `max_accel` and `max_decel` [m/s^2] (SUMO's passenger car: 2.6 and 4.5).
  double velocity_window = 1.0;
  double max_accel = 3.0;
  double max_decel = 5.0;

  bool Validate(std::string* error) const;
};

// Everything the estimators take: the paper's method (`lfm`) first, then the rivals'.
struct EstimatorParams {
  LikelihoodFieldParams model;
  ScalingSeriesParams search;
  // Points are merged on an xy grid of this cell size [m] before scoring (centroid per cell):
  // flattens the weights of dense clusters and bounds the cost. 0 disables it.
  double voxel_size = 0.1;
  // Each merged point weighs (points in its cell)^voxel_weight_exponent, normalised to mean 1
  // (point_preparation.h). 1 scores faces, which stack many points per cell, above roofs, as
  // the raw points would; 0 weighs every cell alike.
  double voxel_weight_exponent = 0.5;
  // Score with the precomputed likelihood field (bilinear lookups) rather than the exact erf
  // model (Eq. 4). The two agree within 1 cm and 0.2 degrees (tests/test_lfm_estimator.cpp).
  bool use_precomputed_field = true;
  // [m], cell size of the precomputed field of the real model (Algorithm 1, lines 10-12); the
  // relaxed levels use relaxed_field_resolution. 0.01 m: 5.6 MB for the real model; 0.02 m
  // misses the exact model's optimum by up to 1.3 cm.
  double field_resolution = 0.01;
  // [m], cell size of the relaxed levels' fields (Algorithm 1, line 5), which only rank the
  // particles of the annealing; in [field_resolution, sigma].
  double relaxed_field_resolution = 0.02;
  // How the relaxed levels' fields are read: at the nearest node (one read per point; the
  // relaxed fields are smooth on the scale of sigma, 5 nodes) or bilinearly between the four
  // around the point (as the real model's field always is).
  FieldLookup relaxed_field_lookup = FieldLookup::kNearest;
  int min_points = 3;              // fewer valid points give Status::kTooFewPoints
  // Points farther than this from the sensor origin in x or y [m] are dropped as invalid
  // (at most 1e5: keeps voxel indices within 32 bits).
  double max_abs_coordinate = 1.0e4;
  // At most this many valid points are scored: a larger cluster is thinned to every k-th valid
  // point (k the smallest that fits, no randomness) before anything else, which bounds every
  // method's memory and time whatever the input (a vehicle in one HDL-64E spin has < 50 000;
  // the whole spin ~130 000). PoseEstimate::num_used tells how many were kept. In [1, 1e8].
  int max_points = 200000;

  // The rivals (the voxel grid, min_points, max_abs_coordinate and the search above apply to
  // every method that uses them).
  PetrovskayaParams petrovskaya;
  LShapeParams lshape;
  SizePriorParams size_prior;    // lshape-corrected
  FaceFitParams face_fit;        // lshape-corrected
  SizeClassParams size_classes;  // lfm-sized
  FlipCheckParams flip_check;     // lfm, lfm-sized, lfm-given-size
  SeeThroughParams see_through;   // the same
  FrontCheckParams front_check;   // the same, for a model with LikelihoodFieldParams::raked_front
  TrackerParams tracker;          // track: methods (birth_method is the name after "track:")

  bool Validate(std::string* error) const;
};

}  // namespace velopose::estimator
