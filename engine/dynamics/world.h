#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/dynamics/broad_phase.h"
#include "engine/dynamics/contact.h"
#include "engine/dynamics/contact_law.h"
#include "engine/dynamics/integrator.h"
#include "engine/dynamics/thread_team.h"
#include "engine/geometry/overlap.h"
#include "engine/geometry/vec2.h"

namespace edwards {

// A run that cannot go on: unstable integration, grains inside each other, a grain out of the
// box. The message names the bodies and the time.
class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A grain shape: convex polygon in body coordinates, centroid at the origin.
struct GrainShape {
  int sides = 0;
  double circumradius = 0.0;  // r of the contact law (largest vertex distance from the centroid)
  double area = 0.0;
  double mass = 0.0;
  double inertia = 0.0;  // about the centroid
  double shortest_edge = 0.0;
  std::vector<Vec2> vertices;
};

// A wall: a fixed rectangle of infinite mass.
struct Wall {
  std::array<Vec2, 4> vertices;  // counter-clockwise
  Vec2 centre;
  Aabb box;
};

// Most threads one world may step with.
inline constexpr int kMaxThreads = 64;

struct WorldConfig {
  ContactMaterial material;
  double density = 1.0;  // areal, kg/m^2
  // Gear6 at 1e-5 s: stable for the paper's material (its damping limit is 1.67e-5 s; at the
  // paper's 5e-5 s gear6 is unstable, docs/convergence.md). Every default of a scene is taken
  // from here and from ContactMaterial.
  double time_step = 1e-5;
  IntegratorKind integrator = IntegratorKind::kGear6;
  // Fat-box margin of the broad phase as a fraction of the smallest circumradius. It changes
  // no result, only how often the candidates are listed again: 0.3 costs 6 % less CPU per
  // paper tap than 0.1 (2.9x fewer rebuilds; docs/PERFORMANCE.md, "The broad phase's margin").
  double broad_phase_margin_fraction = 0.3;
  // Largest overlap area, as a fraction of the smaller grain's area, before the run is stopped.
  double max_overlap_fraction = 0.2;
  // Threads that share each step. Results are the same bits for every count: each body and
  // each contact is computed on its own, and the forces on a body are summed in contact order.
  int threads = 1;
};

// The region a grain must stay in; a grain whose centre leaves it stops the run.
struct Container {
  double min_x = 0.0;
  double max_x = 0.0;
  double min_y = 0.0;
  double max_y = 0.0;
};

// Grains, walls and their contacts, advanced by the contact law of the paper and the chosen
// integrator. Coordinates of body i, once stepped: x = r[0][i], y = r[0][n + i],
// angle = r[0][2n + i].
class World {
 public:
  explicit World(const WorldConfig& config);

  // Returns the index of a shape for a regular polygon (shared between bodies).
  int add_regular_shape(int sides, double circumradius);
  void add_wall(Vec2 lower_left, Vec2 upper_right);
  void set_container(const Container& container) { container_ = container; }
  // Adds a body; all bodies must be added before the first step.
  int add_body(int shape, Vec2 position, double angle, Vec2 velocity, double angular_velocity);

  // Advances by one time step under the uniform acceleration `gravity`.
  void step(Vec2 gravity);

  int body_count() const { return static_cast<int>(shape_of_body_.size()); }
  double time() const { return time_; }
  std::uint64_t step_count() const { return steps_; }
  double time_step() const { return config_.time_step; }
  const WorldConfig& config() const { return config_; }

  Vec2 position(int i) const;
  double angle(int i) const;
  Vec2 velocity(int i) const;
  double angular_velocity(int i) const;
  const GrainShape& shape(int i) const { return shapes_[shape_of_body_[i]]; }
  const std::vector<GrainShape>& shapes() const { return shapes_; }
  const std::vector<Wall>& walls() const { return walls_; }
  // Vertices of body i at its current (corrected) position.
  void body_vertices(int i, std::vector<Vec2>& out) const;
  double kinetic_energy() const;
  // The candidate pairs, and (same index, valid where the record is touching) what the last
  // step found at each.
  const std::vector<ContactRecord>& contacts() const { return contacts_; }
  const std::vector<ContactOutput>& contact_outputs() const { return outputs_; }
  int touching_contact_count() const;
  std::uint64_t broad_phase_rebuilds() const { return broad_phase_.rebuild_count(); }

  // Shortest contact time over the pair types present: the stiffest contact is face on face,
  // stiffness E L / l with L the shorter edge, t_c = pi sqrt(m_perp l / (E L)).
  struct ContactTime {
    double seconds = 0.0;
    std::string pair;  // which pair type, e.g. "sides=10 r=0.00636 on wall"
  };
  ContactTime shortest_contact_time() const;

  // Largest damping rate (1/s) that the contact law can put on one coordinate of one grain:
  // the tangential dampers sqrt((2/7) E m_par) of `contacts` simultaneous contacts acting on
  // its rotation (arm r, rate c r^2 / J) and the normal dampers gamma sqrt(E m_perp) L / l of
  // half of them acting on its translation; one or two of the contacts may be walls (whose
  // pair's m_par is larger, so their dampers are stronger). An explicit integrator is stable only
  // while rate x dt stays below its limit (kGear6DampingLimit, kVerletDampingLimit).
  struct DampingRate {
    double per_second = 0.0;
    std::string what;
  };
  DampingRate largest_damping_rate(int contacts) const;

  // The full dynamic state (laid out compactly once the world has stepped).
  const IntegratorState& integrator_state() const { return state_; }

  // Everything the next step reads: all Gear derivatives, the histories of the touching
  // contacts (keyed by pair), the clock. The broad phase and the narrow-phase warm start are
  // rebuilt on restore; neither changes results (contacts are summed in pair order).
  struct Snapshot {
    IntegratorState state;
    std::vector<std::pair<BodyPair, ContactHistory>> histories;  // sorted by pair
    double time = 0.0;
    std::uint64_t steps = 0;
  };
  Snapshot snapshot() const;
  // Restores a snapshot taken from a world built from the same scene. Throws
  // std::invalid_argument if the snapshot does not fit (body count, integrator).
  void restore(const Snapshot& snapshot);

 private:
  void initialize(Vec2 gravity);
  void prepare_broad_phase();
  void relayout(std::size_t stride);
  void update_vertices(std::size_t begin, std::size_t end);
  void update_contacts();
  void build_incidence();
  PairCoefficients coefficients_of(const BodyPair& pair) const;
  // What stops a run at a contact; the message is built by report_fault.
  enum class ContactFault : std::uint8_t { kNone, kContained, kTooDeep };
  struct ContactPass;
  static void end_contact(const ContactPass& pass, std::size_t c);
  // Overlap and force of candidate c, whose cheap rejection failed.
  static ContactFault evaluate_contact(const ContactPass& pass, std::size_t c);
  [[noreturn]] void report_fault(std::size_t c, ContactFault fault) const;
  void compute_accelerations(Vec2 gravity);
  IndexRange owned_bodies(int member) const {
    const auto m = static_cast<std::size_t>(member);
    return {body_share_[m], body_share_[m + 1]};
  }
  void check_container() const;
  [[noreturn]] void report_non_finite() const;
  std::span<const Vec2> vertices_of(std::uint32_t i) const;

  WorldConfig config_;
  std::vector<GrainShape> shapes_;
  // Every shape's vertices, one after the other, and where each shape's begin.
  std::vector<Vec2> shape_vertices_;
  std::vector<std::uint32_t> shape_vertex_offset_;
  std::vector<Wall> walls_;
  std::optional<Container> container_;

  // Per body.
  std::vector<int> shape_of_body_;
  std::vector<double> radius_;
  std::vector<double> inverse_mass_;
  std::vector<double> inverse_inertia_;
  std::vector<std::uint32_t> local_vertex_offset_;  // into shape_vertices_
  std::vector<std::uint32_t> vertex_offset_;        // into world_vertices_
  std::vector<std::uint32_t> vertex_count_;
  std::vector<Vec2> world_vertices_;

  IntegratorState state_;
  std::size_t stride_ = 0;  // length of each coordinate block in state_ (body count once stepped)
  std::vector<double> velocity_;      // 3n, evaluated velocities
  std::vector<double> acceleration_;  // 3n: force/mass + gravity, torque/J

  BroadPhase broad_phase_;
  std::vector<ContactRecord> contacts_;
  std::vector<ContactRecord> contacts_scratch_;
  // Per step, of each contact: the outputs for measurements, and the loads on its two bodies
  // (entries 2 c and 2 c + 1), each contact writing only its own entries so that threads never
  // write near each other; the force sums read the loads.
  std::vector<ContactOutput> outputs_;
  std::vector<ContactLoad> loads_;
  // The loads on each body in contact order: the byte offsets in loads_ of entries
  // 2 c + (1 if the body is the pair's j), body b's from incidence_offset_[b] to
  // incidence_offset_[b + 1].
  std::vector<std::uint32_t> incidence_offset_;
  std::vector<std::uint32_t> incidence_;
  // Member m of the team owns bodies [body_share_[m], body_share_[m + 1]) and the contacts
  // [contact_share_[m], contact_share_[m + 1]) whose pair's i they hold: equal numbers of
  // contacts, set at each rebuild of the candidate list. Any split gives the same results.
  std::vector<std::size_t> body_share_;
  std::vector<std::size_t> contact_share_;

  // The step's threads; a copied world gets a team of its own of the same size.
  struct Team {
    explicit Team(int size) : team(std::make_unique<ThreadTeam>(size)) {}
    Team(const Team& o) : team(std::make_unique<ThreadTeam>(o.team->size())) {}
    Team& operator=(const Team& o) {
      if (this != &o) team = std::make_unique<ThreadTeam>(o.team->size());
      return *this;
    }
    Team(Team&&) = default;
    Team& operator=(Team&&) = default;
    ~Team() = default;
    std::unique_ptr<ThreadTeam> team;
  };
  Team team_;
  struct MemberResult {
    std::size_t first_fault = 0;
    ContactFault fault = ContactFault::kNone;
    double sum = 0.0;  // of accelerations and velocities, for the finiteness check
  };
  std::vector<MemberResult> member_results_;

  double time_ = 0.0;
  std::uint64_t steps_ = 0;
  bool initialized_ = false;
};

}  // namespace edwards
