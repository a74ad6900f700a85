// Typed form of a scene file. The YAML is parsed once into these structs (scene_loader.h) and
// validated there; the engine only ever sees validated values. Every field names its SI unit.
// docs/scene-format.md documents each key, its unit, default and allowed range.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "soil_dem/core/types.h"
#include "soil_dem/scene/model_reduction.h"

namespace soil_dem::labtest {
struct LabtestConfig;  // labtest/labtest_config.h: only declared here, so it can change alone
}

namespace soil_dem::scene {

struct MaterialConfig {
  std::string name;
  double density = 2600.0;         // kg/m^3, > 0
  double youngs_modulus = 1e7;     // Pa, > 0 (Hertz-Mindlin and size-scaled linear laws)
  double poisson_ratio = 0.3;      // -, [0, 0.5)
};

// Normal laws and the papers that use them (docs/references.md); the linear law is used by
// "Shallow foundation", "Excavator buckets" and Orosz et al. (all n.d.).
enum class NormalLaw {
  linear,         // f_n = k_n delta
  scaled_linear,  // f_n = (pi/2) E r delta, r = harmonic-mean radius (Obermayr & Dressler n.d.)
  hertz           // f_n = 4/3 E* sqrt(R* delta) delta (Yang & Wang n.d.)
};

// Contact cohesion of a material pair (docs/contact-models.md).
enum class CohesionModel { none, luding, capillary };
struct CohesionConfig {
  CohesionModel model = CohesionModel::none;
  // Luding 2008 hysteretic law; k1 is the pair's normal_stiffness (normal: linear). B_n and B_t
  // of "Excavator buckets" n.d. are k2_max and k_c.
  double unloading_stiffness = 0;       // k2_max (Luding's \hat k_2; B_n), N/m, > k1
  double cohesive_stiffness = 0;        // k_c (B_t), N/m, >= 0
  double plastic_overlap_fraction = 0;  // phi_f, -, (0, 1]
  // Linear capillary cohesion (Obermayr & Dressler n.d.): attraction f_c at contact falling
  // linearly to 0 at the rupture distance.
  double max_force = 0;         // f_c, N, > 0
  double rupture_distance = 0;  // d_r, m, > 0 (surface gap at which the bridge breaks)
};

// Parallel bond (Potyondy & Cundall 2004) created at preparation time between particles of this
// pair whose surface gap is below `gap` (docs/contact-models.md).
struct BondConfig {
  double gap = 0;                   // m, >= 0
  double normal_stiffness = 0;      // \bar k_n, Pa/m, > 0
  double shear_stiffness = 0;       // \bar k_s, Pa/m, > 0
  double radius_multiplier = 1;     // \bar lambda, -, (0, 1]
  double tensile_strength = 0;      // \bar sigma_c, Pa, > 0
  double shear_strength = 0;        // \bar tau_c, Pa, > 0
};

// One entry of the material-pair table. Symmetric: (a, b) also serves (b, a).
struct InteractionConfig {
  std::string material_a;
  std::string material_b;
  NormalLaw normal = NormalLaw::hertz;
  double normal_stiffness = 0.0;      // N/m, > 0, linear law only
  double tangential_stiffness = 0.0;  // N/m, >= 0, linear law; default 2/7 k_n
  // size-scaled linear: k_t = ratio * k_n; default 2/7 (equal normal/tangential periods)
  double tangential_stiffness_ratio = 2.0 / 7.0;  // -, [0, 10]
  double restitution = 0.5;           // -, (0, 1]
  double friction = 0.5;              // mu, -, [0, 10]
  double rolling_friction = 0.0;      // mu_r, -, [0, 10]; 0 disables rolling resistance
  double rolling_damping = 0.0;       // -, [0, 1]: fraction of critical rolling damping
  CohesionConfig cohesion;            // model none: dry contact
  std::optional<BondConfig> bond;     // no bonds without it
};

struct Vec3Config {
  double x = 0, y = 0, z = 0;
};

struct BoxRegion {
  Vec3Config min, max;  // m
};
struct CylinderRegion {
  Vec3Config base_center;  // m, centre of the bottom disc
  double radius = 0;       // m
  double height = 0;       // m, along +z
};
using Region = std::variant<BoxRegion, CylinderRegion>;

struct UniformGrading {
  double min_diameter = 0;  // m
  double max_diameter = 0;  // m
};
struct SievePoint {
  double diameter = 0;         // m
  double percent_passing = 0;  // %, by mass, [0, 100]
};
struct SieveGrading {
  std::vector<SievePoint> points;  // strictly increasing diameter and percent passing
};
using Grading = std::variant<UniformGrading, SieveGrading>;

struct ExplicitSphere {
  Vec3Config position;  // m
  double radius = 0;    // m
  Vec3Config velocity;  // m/s
  Vec3Config angular_velocity;  // rad/s
  bool fixed = false;
};

struct ExplicitParticles {
  std::string material;
  std::vector<ExplicitSphere> spheres;
};

// Simple cubic lattice filling a box region; jitter is a uniform offset per coordinate.
struct LatticeParticles {
  std::string material;
  BoxRegion region;
  double radius = 0;   // m
  double spacing = 0;  // m, >= 2 radius
  double jitter = 0;   // m, [0, (spacing - 2 radius) / 2]
  std::optional<std::array<int, 3>> counts;  // cells per axis; default: as many as fit
};

// Random sequential insertion without overlap.
struct RandomParticles {
  std::string material;
  Region region;
  Grading grading;
  std::optional<long> count;             // number of spheres
  std::optional<double> solid_fraction;  // target volume fraction in the region, (0, 0.6]
  long max_attempts_per_particle = 1000;
};

// Rigid clumps of overlapping spheres (Orosz et al. n.d.) inserted at random positions and
// orientations without overlap. The template is built in ("equant", "flat": longest dimension 1) or
// given as spheres in its own frame; every length of the template is multiplied by `scale`.
struct ClumpSphereConfig {
  Vec3Config centre;  // m (before scale), template frame
  double radius = 0;  // m (before scale), > 0
};
struct ClumpParticles {
  std::string material;
  std::string template_name;               // built-in name, or "" for `spheres`
  std::vector<ClumpSphereConfig> spheres;  // the template when template_name is ""
  double scale = 1;                        // -, > 0
  BoxRegion region;                        // m, the clumps' bounding spheres stay inside
  long count = 0;                          // clumps, >= 1
  long max_attempts_per_clump = 1000;
};

using ParticleSource = std::variant<ExplicitParticles, LatticeParticles, RandomParticles, ClumpParticles>;

// Prescribed motion of a wall or its servo law (the lab tests' stress-controlled walls).
struct FixedMotion {};
struct VelocityMotion {
  Vec3Config velocity;  // m/s
};
struct ServoMotion {
  double target_force = 0;  // N, along the wall's inward normal (compression positive)
  double gain = 0;          // m/s per N, > 0
  double max_speed = 0;     // m/s, > 0
};
using WallMotion = std::variant<FixedMotion, VelocityMotion, ServoMotion>;

struct PlaneWall {
  Vec3Config point;   // m
  Vec3Config normal;  // unit after normalisation; points into the particle side
};
enum class BoxFace { xmin, xmax, ymin, ymax, zmin, zmax };
struct BoxWall {
  Vec3Config min, max;              // m; particles are inside
  std::vector<BoxFace> faces;       // default all six
};
struct CylinderWall {
  Vec3Config axis_point;      // m
  Vec3Config axis_direction;  // normalised
  double radius = 0;          // m; particles are inside
};
using WallGeometry = std::variant<PlaneWall, BoxWall, CylinderWall>;

struct WallConfig {
  std::string name;
  std::string material;
  WallGeometry geometry;
  WallMotion motion;
  // rad/s, constant; a plane turns about its normal through its point, a cylinder about its axis
  // (the loader refuses any other direction, and any rotation of a box).
  Vec3Config angular_velocity;
};

// A kinematically driven tool (the excavator bucket, or any rigid mesh): docs/scene-format.md,
// "tools". Paths are resolved against the scene file's folder by the loader.
struct TrajectoryPointConfig {
  double time_from_start = 0;         // s, >= 0, strictly increasing along the list
  std::vector<double> positions;      // rad (or m), one per joint
  std::vector<double> velocities;     // rad/s, empty or one per joint
  std::vector<double> accelerations;  // rad/s^2, empty or one per joint (needs velocities)
};
struct JointTrajectoryConfig {
  std::vector<std::string> joints;
  std::vector<TrajectoryPointConfig> points;
};
// Cartesian arc of the bucket tip in the arm plane (tool::ArcPath).
struct ArcConfig {
  double centre_x = 0, centre_z = 0;  // m
  double radius = 3.20;               // m, > 0
  double start_angle = 0;             // rad
  double sweep = -3.14159265358979323846;  // rad, != 0
  double tip_speed = 0.41;            // m/s, > 0
  bool pitch_follows_arc = true;      // pitch: follow_arc (true) or fixed
  double pitch_offset = 0;            // rad
  double sample_interval = 0.05;      // s, > 0
  double start_time = 0;              // s, >= 0
  std::vector<std::string> seed_joints;  // optional IK seed (default: the mid configuration)
  std::vector<double> seed_positions;    // rad
};
struct RobotToolConfig {
  std::string urdf;                   // resolved path
  std::string bucket_link = "bucket";
  // The frame an arc puts on its circle (robot.tip_link); empty: `bucket_tip` when the URDF has
  // it below the bucket link, else the bucket link.
  std::string tip_link;
  std::optional<JointTrajectoryConfig> trajectory;  // exactly one of trajectory / arc
  std::optional<ArcConfig> arc;
};
struct RigidMotionConfig {
  Vec3Config velocity;          // m/s, of the body origin
  Vec3Config angular_velocity;  // rad/s, world frame, about the body origin
  Vec3Config origin;            // m, body origin at t = 0 (world)
};
struct MeshToolConfig {
  std::string file;  // resolved path
  Vec3Config scale{1, 1, 1};
  RigidMotionConfig motion;
};
struct StrikePlaneConfig {
  Vec3Config point;   // m, body frame
  Vec3Config normal;  // unit, body frame, pointing out of the cavity (out of the mouth)
};
// Archard wear of the tool surface ("Excavator buckets" n.d., sec. 4.5): volume = coefficient x
// work / hardness.
struct WearConfig {
  double coefficient = 1e-4;  // -, > 0
  double hardness = 2e9;      // Pa, > 0
};
// How a sphere's contacts with the dilated mesh are formed (docs/tool-contact.md).
enum class ToolCurvature { flat, rounded };
struct ToolContactConfig {
  double merge_angle = 0.3490658503988659;  // rad, [0, pi/2): near-parallel contacts are one
  ToolCurvature curvature = ToolCurvature::flat;  // radius the law sees at edges and vertices
};
struct ToolConfig {
  std::string name;
  std::string material;
  double sphero_radius = 0.01;  // m, > 0
  std::variant<RobotToolConfig, MeshToolConfig> source;
  // Closes the cavity for the fill measurement; robot tools default to the bucket of urdf/
  // (docs/bucket.md), mesh tools have no fill without it.
  std::optional<StrikePlaneConfig> strike_plane;
  WearConfig wear;
  ToolContactConfig contact;
};

struct DepositionConfig {
  bool enabled = false;
  double kinetic_energy_per_particle = 1e-9;  // J, > 0: settle until mean KE falls below
  double max_time = 10.0;                      // s, > 0
  double check_interval = 0.01;                // s, > 0
  // mu, [0, 10]: friction of every pair while depositing (lower gives a denser bed); the scene's
  // friction is restored afterwards. Unset: the scene's friction throughout.
  std::optional<double> friction;
};

// Radius expansion to a target porosity (docs/particle-models.md): without gravity and with the
// friction lowered, all radii are scaled in small stages, each followed by a relaxation, until the
// porosity measured in `region` is the target; then friction and gravity are restored and the
// sample is settled (deposition settings of the scene, or their defaults).
struct RadiusExpansionConfig {
  double target_porosity = 0;       // -, within the grading's reachable range (loader checks)
  std::optional<BoxRegion> region;  // m, measurement box; default: the particles' bounding box
                                    // shrunk by two largest diameters on every side
  double friction = 0;              // mu during the expansion, [0, 10]
  double tolerance = 0.005;         // -, (0, 0.05]: accepted |porosity - target| after the settle
                                    // (a miss is an error); the expansion stops within a quarter
  double growth_per_stage = 0.005;  // -, (0, 0.1]: largest relative radius change per stage
  long stage_steps = 200;           // steps of relaxation after each radius change, >= 1
  double max_time = 5.0;            // s, > 0: simulated time allowed for the expansion
};
// Undercompaction in layers (Jiang et al., Computers and Geotechnics 30:579, 2003, with one void
// ratio for every layer and a slow decompression, as "Shallow foundation" n.d. uses;
// docs/particle-models.md): the particles are split by height into `layers`; each is dropped
// loosely on the previous ones and a piston (a plane wall of the scene) pushes it down to the
// height at which the layers so far hold the target porosity, then rises slowly until it no longer
// touches. Then the sample settles.
struct UndercompactionConfig {
  double target_porosity = 0;        // -, within the grading's reachable range (loader checks)
  long layers = 0;                   // >= 1
  double piston_speed = 5.0;         // m/s, > 0: compression ("Shallow foundation" n.d., Table 2)
  double decompression_speed = 0.05; // m/s, > 0: withdrawal after each compression
  std::string piston;                // wall (face) name; "": the only plane wall facing down
  double tolerance = 0.01;           // -, (0, 0.05]: accepted |porosity - target| after the settle
                                     // (measurement box; a miss is an error)
};
struct PreparationConfig {
  bool enabled = false;
  RadiusExpansionConfig radius_expansion;
  std::optional<UndercompactionConfig> undercompaction;  // set: this method, not radius_expansion
};

struct TimeStepConfig {
  std::optional<double> dt;                    // s, absolute
  std::optional<double> fraction_of_critical;  // -, (0, 1]; default 0.2 if neither is given
  bool allow_unstable = false;
  // The scene named its step (dt, fraction_of_critical or a preset): a saved bed then runs at it.
  // Otherwise the bed continues at the step it was integrated with (particles.from_file).
  bool chosen = false;
};

// Sleeping grains (docs/speed-accuracy.md#sleeping-grains): in a dig most of the bin is at rest,
// far from the bucket. A grain that has stayed slow for rest_time, outside every tool's reach
// grown by tool_clearance, is put to sleep: it is no longer integrated, and pairs of sleepers are
// not evaluated (their springs keep their history). It wakes when a tool's reach comes within the
// clearance, when an awake grain touching it moves faster than wake_speed, or when a wall it
// touches moves. Off unless enabled; a scene without it runs the kernels it ran before.
struct SleepConfig {
  bool enabled = false;
  double speed = 0.005;         // m/s, > 0: slower than this (and spinning slower than speed / r) is at rest
  double rest_time = 0.05;      // s, > 0: at rest this long before sleeping
  double tool_clearance = 0.1;  // m, > 0: no sleep within the tools' bounding spheres grown by this
  double wake_speed = 0;        // m/s, >= speed: a touching grain this fast wakes a sleeper; 0 = 4 x speed
  // Every balance_interval steps every contact of the sleepers is evaluated: a sleeper whose net
  // force has changed by more than `unbalance` times its weight since its first such check asleep
  // wakes (a load reached it without moving it).
  // Off by default (0): measured on a settled bed, a threshold of the grain's weight is crossed by
  // the neighbours' vibration alone (0.5 m g over a stiffness k is 2e-8 m there), waking the bed.
  long balance_interval = 0;    // steps, >= 0; 0: no balance check
  double unbalance = 0.5;       // -, > 0, of the grain's weight
};

struct SimulationConfig {
  Vec3Config gravity{0, 0, -9.81};  // m/s^2
  TimeStepConfig time_step;
  double duration = 0;       // s, > 0
  unsigned long seed = 1;    // random generation and jitter
  double skin = 0;           // m, >= 0; 0 means skin_fraction * smallest radius
  // -, (0, 2]: the skin as a share of the smallest radius when `skin` is 0. A larger skin
  // rebuilds the neighbour list less often and checks more pairs per step; the forces are the
  // same bits either way (the list holds every contact), so it is a pure speed knob, which the
  // presets set for digs, where the bucket keeps the grains moving.
  double skin_fraction = 0.2;
  double global_damping = 0; // Cundall lambda, -, [0, 1)
  int threads = 0;           // 0 = OpenMP default
  double blowup_factor = 10; // stop if total energy grows by this factor in 100 steps, > 1
  // Stop if the total energy exceeds this factor times what the run held when counting began
  // plus the work of walls and tools since (slow growth the factor per 100 steps misses), > 1.
  double energy_growth_factor = 2;
  // Stop if a contact's overlap exceeds this fraction of the smaller radius while stepping (the
  // spheres are passing through each other or through a wall), > 0.
  double overlap_limit = 1.0;
  // Plane strain (2-D): spheres on the y = 0 plane move in x-z and spin about y only
  // (docs/particle-models.md). Generation places every centre at y = 0.
  bool plane_strain = false;
  // Model reduction (scene/model_reduction.h, docs/speed-accuracy.md): the preset, and the two
  // knobs it fills unless the scene sets them. Applied by the loader.
  Preset preset = Preset::none;
  double softening = 1;        // -, [1, 1e4]: contact stiffnesses divided by this
  double coarse_graining = 1;  // -, [1, 5]: generated grain diameters multiplied by this
  // grains, >= 0; 0: none. The generated bed coarse-grained to at most this many grains: the
  // loader turns it into coarse_graining from the scene's expected count (capped at 5).
  long grain_budget = 0;
  SleepConfig sleep;           // `simulation.sleep`
  // The knobs a preset filled rather than the scene: where the scene cannot take one (a saved
  // bed cannot be coarse-grained, a lab test cannot sleep) the preset's is dropped and
  // preset_note says why (printed by the loader and by `soil_dem check`); an explicit key is
  // refused there instead.
  bool grain_budget_from_preset = false;
  bool sleep_from_preset = false;
  std::string preset_note;
};

struct DomainConfig {
  Vec3Config min, max;  // m; particles leaving it are removed and counted
};

enum class SeriesQuantity {
  time,
  step,
  kinetic_energy,               // J, translational + rotational
  translational_kinetic_energy, // J
  rotational_kinetic_energy,    // J
  gravitational_energy,         // J, relative to z = 0 along gravity
  elastic_energy,               // J, stored in contact springs
  damping_dissipation,          // J, cumulative
  friction_dissipation,         // J, cumulative
  total_energy,                 // J, kinetic + gravitational + elastic
  energy_balance,               // J, total + dissipated - external work
  contact_count,                // particle-particle contacts
  wall_contact_count,
  coordination_number,          // 2 * contacts / particles
  wall_forces,                  // N, three columns (x, y, z) per wall
  max_overlap_ratio,            // -, max delta / R*
  particle_count,
  tool_forces,                  // N, fx fy fz per tool, world frame
  tool_torques,                 // N m, about the tool (bucket) origin, world frame
  tool_forces_body,             // N, fx fy fz per tool, tool (bucket) frame
  tool_work,                    // J, cumulative work of each tool on the soil
  tool_fill,                    // count, mass kg, solid volume m^3 inside each tool's cavity
  tool_torques_body,            // N m, about the tool origin, tool (bucket) frame
  tool_wrench_mean,             // N, N m: mean wrench since the previous row, world and tool frame
  tool_pose,                    // m, 1: tool origin (world) and orientation quaternion w x y z
  tool_energy_per_volume,       // J/m^3: work over the fill's solid and bulk volume
  broken_bonds                  // bonds broken since the start (count)
};

struct TimeSeriesOutput {
  std::string file = "timeseries.csv";
  double interval = 0;  // s, > 0
  std::vector<SeriesQuantity> quantities;
};

struct TraceOutput {
  std::string file = "traces.csv";
  double interval = 0;  // s, > 0
  std::vector<long> ids;
};

struct FrameOutput {
  std::string file = "frames.h5";
  double interval = 0;    // s, > 0
  bool contacts = false;  // also store the contact list with forces
  int compression = 4;    // gzip level, [0, 9]
};

// A restart file rewritten at intervals (io/checkpoint.h), so that a long run stopped on the way
// continues with `soil_dem run --resume` exactly as it would have run on.
struct CheckpointOutput {
  std::string file = "checkpoint.h5";
  double interval = 0;  // s of simulated time, > 0
};

struct OutputConfig {
  std::optional<TimeSeriesOutput> timeseries;
  std::optional<TraceOutput> traces;
  std::optional<FrameOutput> frames;
  std::optional<CheckpointOutput> checkpoint;
};

struct SceneConfig {
  std::string source;  // file path the scene came from (for messages)
  std::string name;
  std::vector<MaterialConfig> materials;
  std::vector<InteractionConfig> interactions;
  std::vector<ParticleSource> particles;
  // `particles: {from_file: bed.h5}`: the particles (and their contact history) come from a saved
  // bed (io/bed_file.h) instead of `particles`; resolved path, empty when not used.
  std::string bed_file;
  std::vector<WallConfig> walls;
  std::vector<ToolConfig> tools;
  DomainConfig domain;
  SimulationConfig simulation;
  DepositionConfig deposition;
  PreparationConfig preparation;
  OutputConfig outputs;
  // `labtest:` (docs/lab-tests.md), read by `soil_dem labtest`; null when the scene has none.
  std::shared_ptr<const labtest::LabtestConfig> labtest;
};

}  // namespace soil_dem::scene
