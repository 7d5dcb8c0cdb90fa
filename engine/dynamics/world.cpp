#include "engine/dynamics/world.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "engine/geometry/lanes.h"
#include "engine/geometry/polygon.h"
#include "engine/geometry/sin_cos.h"

namespace edwards {

namespace {

std::string format_time(double t) {
  std::ostringstream s;
  s.precision(9);
  s << t;
  return s.str();
}

double shortest_edge(std::span<const Vec2> v) {
  double shortest = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < v.size(); ++k) {
    shortest = std::min(shortest, length(v[(k + 1) % v.size()] - v[k]));
  }
  return shortest;
}

}  // namespace

World::World(const WorldConfig& config) : config_(config), team_(std::max(1, config.threads)) {
  if (!(config.time_step > 0.0) || !std::isfinite(config.time_step)) {
    throw std::invalid_argument("time_step must be a finite number > 0");
  }
  if (config.threads < 1 || config.threads > kMaxThreads) {
    throw std::invalid_argument("threads must be 1.." + std::to_string(kMaxThreads));
  }
  state_.kind = config.integrator;
  state_.time_step = config.time_step;
}

int World::add_regular_shape(int sides, double circumradius) {
  for (std::size_t s = 0; s < shapes_.size(); ++s) {
    if (shapes_[s].sides == sides && shapes_[s].circumradius == circumradius) {
      return static_cast<int>(s);
    }
  }
  GrainShape shape;
  shape.sides = sides;
  shape.circumradius = circumradius;
  shape.vertices = regular_polygon(sides, circumradius);
  shape.area = polygon_area(shape.vertices);
  shape.mass = shape.area * config_.density;
  shape.inertia = regular_polygon_inertia(sides, circumradius, shape.mass);
  shape.shortest_edge = shortest_edge(shape.vertices);
  shape_vertex_offset_.push_back(static_cast<std::uint32_t>(shape_vertices_.size()));
  shape_vertices_.insert(shape_vertices_.end(), shape.vertices.begin(), shape.vertices.end());
  shapes_.push_back(std::move(shape));
  return static_cast<int>(shapes_.size() - 1);
}

void World::add_wall(Vec2 lower_left, Vec2 upper_right) {
  Wall w;
  w.vertices = {lower_left, Vec2{upper_right.x, lower_left.y}, upper_right,
                Vec2{lower_left.x, upper_right.y}};
  w.centre = 0.5 * (lower_left + upper_right);
  w.box = Aabb{lower_left.x, lower_left.y, upper_right.x, upper_right.y};
  walls_.push_back(w);
}

int World::add_body(int shape, Vec2 position, double angle, Vec2 velocity,
                    double angular_velocity) {
  if (initialized_) throw std::logic_error("World::add_body after the first step");
  const GrainShape& s = shapes_.at(static_cast<std::size_t>(shape));
  shape_of_body_.push_back(shape);
  radius_.push_back(s.circumradius);
  inverse_mass_.push_back(1.0 / s.mass);
  inverse_inertia_.push_back(1.0 / s.inertia);
  local_vertex_offset_.push_back(shape_vertex_offset_[static_cast<std::size_t>(shape)]);
  vertex_offset_.push_back(static_cast<std::uint32_t>(world_vertices_.size()));
  vertex_count_.push_back(static_cast<std::uint32_t>(s.vertices.size()));
  world_vertices_.resize(world_vertices_.size() + s.vertices.size());

  // The coordinate arrays hold all x, then all y, then all angles, each block `stride_` long.
  // While bodies are added the blocks keep spare room (doubling), so adding n bodies costs
  // O(n); the first step compacts them to stride n.
  const std::size_t index = shape_of_body_.size() - 1;
  if (index >= stride_) relayout(std::max<std::size_t>(16, 2 * stride_));
  const double dt = config_.time_step;
  state_.r[0][index] = position.x;
  state_.r[0][stride_ + index] = position.y;
  state_.r[0][2 * stride_ + index] = angle;
  state_.r[1][index] = velocity.x * dt;
  state_.r[1][stride_ + index] = velocity.y * dt;
  state_.r[1][2 * stride_ + index] = angular_velocity * dt;
  return static_cast<int>(index);
}

void World::relayout(std::size_t stride) {
  const std::size_t n = std::min(stride, stride_);
  IntegratorState grown;
  grown.kind = state_.kind;
  grown.time_step = state_.time_step;
  grown.resize(3 * stride);
  for (std::size_t k = 0; k < 6; ++k) {
    for (std::size_t d = 0; d < 3; ++d) {
      std::copy_n(state_.r[k].begin() + static_cast<std::ptrdiff_t>(d * stride_), n,
                  grown.r[k].begin() + static_cast<std::ptrdiff_t>(d * stride));
    }
  }
  state_ = std::move(grown);
  stride_ = stride;
}

Vec2 World::position(int i) const { return {state_.r[0][i], state_.r[0][stride_ + i]}; }

double World::angle(int i) const { return state_.r[0][2 * stride_ + i]; }

Vec2 World::velocity(int i) const {
  return {state_.r[1][i] / config_.time_step, state_.r[1][stride_ + i] / config_.time_step};
}

double World::angular_velocity(int i) const {
  return state_.r[1][2 * stride_ + i] / config_.time_step;
}

void World::body_vertices(int i, std::vector<Vec2>& out) const {
  const GrainShape& s = shape(i);
  const Vec2 x = position(i);
  double sn = 0.0;
  double c = 0.0;
  sin_cos(angle(i), sn, c);  // as update_vertices, so the two agree bit for bit
  out.resize(s.vertices.size());
  place_polygon(s.vertices.data(), static_cast<std::uint32_t>(s.vertices.size()), x, c, sn,
                out.data());
}

double World::kinetic_energy() const {
  const std::size_t n = shape_of_body_.size();
  const double dt = config_.time_step;
  double e = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const GrainShape& s = shapes_[shape_of_body_[i]];
    const double vx = state_.r[1][i] / dt;
    const double vy = state_.r[1][stride_ + i] / dt;
    const double w = state_.r[1][2 * stride_ + i] / dt;
    e += 0.5 * s.mass * (vx * vx + vy * vy) + 0.5 * s.inertia * w * w;
  }
  return e;
}

int World::touching_contact_count() const {
  return static_cast<int>(std::count_if(contacts_.begin(), contacts_.end(),
                                        [](const ContactRecord& c) { return c.touching; }));
}

World::ContactTime World::shortest_contact_time() const {
  ContactTime best{std::numeric_limits<double>::infinity(), ""};
  const double e = config_.material.young_modulus;
  auto consider = [&](double l, double m_perp, double edge, std::string what) {
    const double t = std::numbers::pi * std::sqrt(m_perp * l / (e * edge));
    if (t < best.seconds) best = ContactTime{t, std::move(what)};
  };
  auto name = [](const GrainShape& s) {
    std::ostringstream o;
    o << "sides=" << s.sides << " r=" << s.circumradius;
    return o.str();
  };
  for (std::size_t a = 0; a < shapes_.size(); ++a) {
    const GrainShape& sa = shapes_[a];
    for (std::size_t b = a; b < shapes_.size(); ++b) {
      const GrainShape& sb = shapes_[b];
      const PairParameters p = grain_pair_parameters(sa.circumradius, sa.mass, sa.inertia,
                                                     sb.circumradius, sb.mass, sb.inertia);
      consider(p.characteristic_length, p.normal_mass, std::min(sa.shortest_edge, sb.shortest_edge),
               name(sa) + " on " + name(sb));
    }
    if (!walls_.empty()) {
      const PairParameters p = wall_pair_parameters(sa.circumradius, sa.mass, sa.inertia);
      consider(p.characteristic_length, p.normal_mass, sa.shortest_edge, name(sa) + " on wall");
    }
  }
  return best;
}

World::DampingRate World::largest_damping_rate(int contacts) const {
  DampingRate best;
  const ContactMaterial& m = config_.material;
  const double k_t = m.tangential_stiffness();
  auto name = [](const GrainShape& s) {
    std::ostringstream o;
    o << "sides=" << s.sides << " r=" << s.circumradius;
    return o.str();
  };
  // The dampers of one contact on the body: tangential on its rotation (arm r), normal and
  // tangential on its translation.
  struct Dampers {
    double rotation = 0.0;
    double translation = 0.0;
  };
  auto dampers = [&](const GrainShape& body, const PairParameters& p, double edge) {
    const double tangential = std::sqrt(k_t * p.tangential_mass);
    const double normal =
        m.damping * std::sqrt(m.young_modulus * p.normal_mass) * edge / p.characteristic_length;
    return Dampers{tangential * body.circumradius * body.circumradius / body.inertia,
                   std::max(normal, tangential) / body.mass};
  };
  // `grain` contacts of one partner shape and `wall` wall contacts; half of all of them act on
  // the translation (the others push from the opposite side).
  auto consider = [&](const GrainShape& body, const Dampers& grain, int grains, const Dampers& wall,
                      int walls, const std::string& partner) {
    const double rotation = grains * grain.rotation + walls * wall.rotation;
    const double translation = 0.5 * (grains * grain.translation + walls * wall.translation);
    const double rate = std::max(rotation, translation);
    if (rate > best.per_second) {
      std::ostringstream o;
      o << "a grain " << name(body) << " with " << contacts << " contacts on " << partner << " ("
        << (rotation >= translation ? "rotation" : "translation") << ")";
      best = DampingRate{rate, o.str()};
    }
  };
  for (const GrainShape& a : shapes_) {
    // A wall pair's tangential mass 1 / (1/m + r^2/J) is twice an equal grain pair's: its
    // damper is sqrt(2) stronger, so a grain with a wall among its contacts damps fastest.
    const Dampers wall =
        dampers(a, wall_pair_parameters(a.circumradius, a.mass, a.inertia), a.shortest_edge);
    for (const GrainShape& b : shapes_) {
      const Dampers grain = dampers(a,
                                    grain_pair_parameters(a.circumradius, a.mass, a.inertia,
                                                          b.circumradius, b.mass, b.inertia),
                                    std::min(a.shortest_edge, b.shortest_edge));
      consider(a, grain, contacts, wall, 0, "grains " + name(b));
      // One wall, or two in a corner.
      for (int walls = 1; walls <= std::min(2, contacts) && !walls_.empty(); ++walls) {
        consider(a, grain, contacts - walls, wall, walls,
                 "grains " + name(b) + (walls == 1 ? " and a wall" : " and two walls"));
      }
    }
  }
  return best;
}

std::span<const Vec2> World::vertices_of(std::uint32_t i) const {
  return {world_vertices_.data() + vertex_offset_[i], vertex_count_[i]};
}

void World::update_vertices(std::size_t begin, std::size_t end) {
  const std::size_t n = shape_of_body_.size();
  const double* x = state_.r[0].data();
  const double* y = x + n;
  const double* a = y + n;
  // Locals: place_polygon is a call, after which the members' data would be loaded again.
  const Vec2* const shapes = shape_vertices_.data();
  const auto* const local_offset = local_vertex_offset_.data();
  const auto* const count = vertex_count_.data();
  Vec2* const out = world_vertices_.data();
  const auto* const offset = vertex_offset_.data();
  const auto place = [&](std::size_t i, double c, double s) {
    place_polygon(shapes + local_offset[i], count[i], Vec2{x[i], y[i]}, c, s, out + offset[i]);
  };
  // Two bodies at a time in lanes (the same bits as one by one).
  std::size_t i = begin;
  for (; i + 1 < end; i += 2) {
    double s[2];
    double c[2];
    sin_cos_2(a[i], a[i + 1], s, c);
    place(i, c[0], s[0]);
    place(i + 1, c[1], s[1]);
  }
  if (i < end) {
    double s = 0.0;
    double c = 0.0;
    sin_cos(a[i], s, c);
    place(i, c, s);
  }
}

void World::update_contacts() {
  const std::size_t n = shape_of_body_.size();
  const std::span<const double> x(state_.r[0].data(), n);
  const std::span<const double> y(state_.r[0].data() + n, n);
  if (!broad_phase_.needs_rebuild(x, y)) return;
  broad_phase_.rebuild(x, y);
  check_container();
  // Carry the contact history of pairs that stay candidates; new pairs start fresh.
  const std::vector<BodyPair>& pairs = broad_phase_.pairs();
  contacts_scratch_.clear();
  contacts_scratch_.reserve(pairs.size());
  std::size_t old = 0;
  for (const BodyPair& p : pairs) {
    while (old < contacts_.size() && contacts_[old].pair.key() < p.key()) ++old;
    if (old < contacts_.size() && contacts_[old].pair.key() == p.key()) {
      contacts_scratch_.push_back(contacts_[old]);
    } else {
      ContactRecord c;
      c.pair = p;
      c.coefficients = coefficients_of(p);
      const double smaller_area =
          p.j >= n ? shapes_[shape_of_body_[p.i]].area
                   : std::min(shapes_[shape_of_body_[p.i]].area, shapes_[shape_of_body_[p.j]].area);
      c.max_overlap_area = config_.max_overlap_fraction * smaller_area;
      contacts_scratch_.push_back(c);
    }
  }
  contacts_.swap(contacts_scratch_);
  build_incidence();
}

void World::build_incidence() {
  const std::size_t n = shape_of_body_.size();
  incidence_offset_.assign(n + 1, 0);
  for (const ContactRecord& c : contacts_) {
    ++incidence_offset_[c.pair.i + 1];
    if (c.pair.j < n) ++incidence_offset_[c.pair.j + 1];
  }
  for (std::size_t b = 0; b < n; ++b) incidence_offset_[b + 1] += incidence_offset_[b];
  incidence_.resize(incidence_offset_[n]);
  // Walking the contacts in order fills each body's list in contact order.
  std::vector<std::uint32_t> cursor(incidence_offset_.begin(), incidence_offset_.end() - 1);
  // Byte offsets into loads_: the force sums then add no index arithmetic per entry.
  constexpr std::size_t kLoad = sizeof(ContactLoad);
  if (2 * contacts_.size() * kLoad > std::numeric_limits<std::uint32_t>::max()) {
    throw std::length_error("World: too many contacts for 32-bit load offsets");
  }
  for (std::size_t c = 0; c < contacts_.size(); ++c) {
    const BodyPair& p = contacts_[c].pair;
    incidence_[cursor[p.i]++] = static_cast<std::uint32_t>(2 * c * kLoad);
    if (p.j < n) incidence_[cursor[p.j]++] = static_cast<std::uint32_t>((2 * c + 1) * kLoad);
  }
  outputs_.assign(contacts_.size(), ContactOutput{});
  // The loads of a contact apart: i's zero, j's its negation (-0.0), which the contact pass
  // then leaves alone while the contact stays apart.
  loads_.resize(2 * contacts_.size());
  for (std::size_t e = 0; e < loads_.size(); e += 2) {
    loads_[e] = ContactLoad{};
    loads_[e + 1] = ContactLoad{-0.0, -0.0, -0.0};
  }

  // Bodies are numbered from the floor up (placement), so a contiguous share of them is a
  // layer of the pile: a member then mostly reads vertices it computed itself.
  const std::size_t members = static_cast<std::size_t>(team_.team->size());
  const std::size_t count = contacts_.size();
  body_share_.assign(members + 1, n);
  contact_share_.assign(members + 1, count);
  body_share_[0] = 0;
  contact_share_[0] = 0;
  for (std::size_t m = 1; m < members; ++m) {
    const std::size_t c = count * m / members;
    body_share_[m] = c < count ? std::max<std::size_t>(contacts_[c].pair.i, body_share_[m - 1]) : n;
    // The first contact of that body, so that each body's contacts stay with its member.
    contact_share_[m] = static_cast<std::size_t>(
        std::lower_bound(contacts_.begin(), contacts_.end(), body_share_[m],
                         [](const ContactRecord& r, std::size_t b) { return r.pair.i < b; }) -
        contacts_.begin());
  }
}

PairCoefficients World::coefficients_of(const BodyPair& p) const {
  const GrainShape& a = shapes_[shape_of_body_[p.i]];
  if (p.j >= shape_of_body_.size()) {
    return pair_coefficients(config_.material,
                             wall_pair_parameters(a.circumradius, a.mass, a.inertia));
  }
  const GrainShape& b = shapes_[shape_of_body_[p.j]];
  return pair_coefficients(
      config_.material,
      grain_pair_parameters(a.circumradius, a.mass, a.inertia, b.circumradius, b.mass, b.inertia));
}

void World::check_container() const {
  if (!container_) return;
  const std::size_t n = shape_of_body_.size();
  const Container& box = *container_;
  for (std::size_t i = 0; i < n; ++i) {
    const double x = state_.r[0][i];
    const double y = state_.r[0][n + i];
    if (x < box.min_x || x > box.max_x || y < box.min_y || y > box.max_y) {
      std::ostringstream m;
      m << "grain " << i << " left the box at t = " << format_time(time_ + config_.time_step)
        << " s (centre at x = " << x << ", y = " << y << ")";
      throw SimulationError(m.str());
    }
  }
}

// The arrays of the contact pass, loaded once per pass: the narrow phase's calls would otherwise
// make every access reload the vectors of the world.
struct World::ContactPass {
  ContactRecord* records;
  ContactOutput* outputs;
  ContactLoad* loads;
  const double* x;
  const double* y;
  const double* vx;
  const double* vy;
  const double* w;
  const double* radius;
  const Vec2* vertices;
  const std::uint32_t* vertex_offset;
  const std::uint32_t* vertex_count;
  const Wall* walls;
  std::uint32_t n;
  ContactMaterial material;
  double time_step;
};

// A contact that ends forgets its spring and leaves zero loads (j's -0.0: i's negated, as
// build_incidence sets them). A record that is not touching already has them, so the pass
// skips it.
void World::end_contact(const ContactPass& pass, std::size_t index) {
  ContactRecord& c = pass.records[index];
  c.touching = false;
  c.history = ContactHistory{};
  pass.loads[2 * index] = ContactLoad{};
  pass.loads[2 * index + 1] = ContactLoad{-0.0, -0.0, -0.0};
}

// Inline in the contact loop: a call per candidate cost 17 instructions of register saves.
[[gnu::always_inline]] inline World::ContactFault World::evaluate_contact(const ContactPass& pass,
                                                                          std::size_t index) {
  using namespace lanes;
  ContactRecord& c = pass.records[index];
  const std::uint32_t i = c.pair.i;
  const std::uint32_t j = c.pair.j;
  const bool wall = j >= pass.n;
  const std::span<const Vec2> p(pass.vertices + pass.vertex_offset[i], pass.vertex_count[i]);
  // The pair's scale, as the narrow phase expects it: 4 (r_i + r_j), 8 r_i on a wall.
  const Overlap ov =
      wall ? convex_overlap(p, pass.walls[j - pass.n].vertices, 8.0 * pass.radius[i], c.cache)
           : convex_overlap(
                 p,
                 std::span<const Vec2>(pass.vertices + pass.vertex_offset[j], pass.vertex_count[j]),
                 4.0 * (pass.radius[i] + pass.radius[j]), c.cache);
  auto apart = [&] {
    if (c.touching) end_contact(pass, index);
    return ContactFault::kNone;
  };
  if (ov.contained) {
    apart();
    return ContactFault::kContained;
  }
  // In lanes (x, y), each lane the bits of the scalar Vec2 expression it stands for.
  const D2 c1 = load(ov.c1);
  const D2 c2 = load(ov.c2);
  const D2 chord = c2 - c1;
  const D2 chord2 = chord * chord;
  const double line_length = std::sqrt(low(chord2) + high(chord2));
  if (!(ov.area > 0.0) || ov.crossings < 2 || !(line_length > 0.0)) return apart();
  if (ov.area > c.max_overlap_area) {
    apart();
    return ContactFault::kTooDeep;
  }
  const D2 xi = pair(pass.x[i], pass.y[i]);
  const D2 xj = wall ? load(pass.walls[j - pass.n].centre) : pair(pass.x[j], pass.y[j]);
  // perp(a) = (-a.y, a.x); negating is exact.
  D2 normal = splat(1.0 / line_length) * negate_low(swapped(chord));
  const D2 towards_j = normal * (xj - xi);
  if (low(towards_j) + high(towards_j) < 0.0) normal = negate_low(negate_high(normal));
  const D2 tangent = negate_low(swapped(normal));
  const D2 s = splat(0.5) * (c1 + c2);
  const D2 arm_i = s - xi;
  const D2 arm_j = s - xj;
  D2 v_rel = pair(pass.vx[i], pass.vy[i]) + splat(pass.w[i]) * negate_low(swapped(arm_i));
  if (!wall) {
    v_rel = v_rel - (pair(pass.vx[j], pass.vy[j]) + splat(pass.w[j]) * negate_low(swapped(arm_j)));
  }
  // (v_rel . normal, v_rel . tangent)
  const D2 vn = v_rel * normal;
  const D2 vt = v_rel * tangent;
  const D2 speeds = lows(vn, vt) + highs(vn, vt);
  const ContactKinematics k{ov.area, line_length, low(speeds), high(speeds)};
  const ContactForce f = contact_force(pass.material, c.coefficients, k, pass.time_step, c.history);
  c.touching = true;
  ContactOutput& out = pass.outputs[index];
  out.overlap_area = ov.area;
  store(s, out.point);
  store(normal, out.normal);
  out.force = f;
  // Force on i; j gets the opposite, and the torque of the opposite about its centre:
  // (cross(arm_i, F), cross(arm_j, F)) in lanes.
  const D2 force = splat(-f.normal) * normal - splat(f.tangential) * tangent;
  const D2 torques =
      lows(arm_i, arm_j) * splat(high(force)) - highs(arm_i, arm_j) * splat(low(force));
  ContactLoad* on = &pass.loads[2 * index];  // on i, on j
  on[0] = ContactLoad{low(force), high(force), low(torques)};
  on[1] = ContactLoad{-low(force), -high(force), wall ? -0.0 : -high(torques)};
  return ContactFault::kNone;
}

void World::report_fault(std::size_t index, ContactFault fault) const {
  const ContactRecord& c = contacts_[index];
  const std::size_t n = shape_of_body_.size();
  const std::uint32_t i = c.pair.i;
  const std::uint32_t j = c.pair.j;
  const bool wall = j >= n;
  const double t = time_ + config_.time_step;
  std::ostringstream m;
  if (fault == ContactFault::kContained) {
    m << "grain " << i << " lies wholly inside " << (wall ? "wall " : "grain ")
      << (wall ? j - n : j) << " at t = " << format_time(t)
      << " s: grains must not be placed inside each other";
    throw SimulationError(m.str());
  }
  const Overlap ov = convex_overlap(
      vertices_of(i), wall ? std::span<const Vec2>(walls_[j - n].vertices) : vertices_of(j));
  const double smaller_area =
      wall ? shapes_[shape_of_body_[i]].area
           : std::min(shapes_[shape_of_body_[i]].area, shapes_[shape_of_body_[j]].area);
  m << "grain " << i << " and " << (wall ? "wall " : "grain ") << (wall ? j - n : j)
    << " overlap by " << 100.0 * ov.area / smaller_area
    << " % of the smaller grain's area at t = " << format_time(t)
    << " s: the integration is unstable (time step too large for the impact speeds?)";
  throw SimulationError(m.str());
}

void World::compute_accelerations(Vec2 gravity) {
  const std::size_t n = shape_of_body_.size();
  ThreadTeam& team = *team_.team;
  member_results_.assign(static_cast<std::size_t>(team.size()), MemberResult{});

  // Each member takes the contacts of its own bodies (body_share_, contact_share_). Each
  // contact's result goes to its own record, so who computes it does not matter; the first
  // fault in contact order is reported, as a serial pass would.
  const std::size_t count = contacts_.size();
  const ContactPass pass{contacts_.data(),       outputs_.data(),
                         loads_.data(),          state_.r[0].data(),
                         state_.r[0].data() + n, velocity_.data(),
                         velocity_.data() + n,   velocity_.data() + 2 * n,
                         radius_.data(),         world_vertices_.data(),
                         vertex_offset_.data(),  vertex_count_.data(),
                         walls_.data(),          static_cast<std::uint32_t>(n),
                         config_.material,       config_.time_step};
  team.run([&](int m) {
    const auto k = static_cast<std::size_t>(m);
    MemberResult& result = member_results_[k];
    result.first_fault = count;
    // The cheap rejections inline (the bounding circles of two grains, a grain's box against a
    // wall's): a third of the candidates of a pile at rest are apart.
    const double* x = pass.x;
    const double* y = pass.y;
    const double* radius = pass.radius;
    const std::size_t end = contact_share_[k + 1];
    for (std::size_t c = contact_share_[k]; c < end; ++c) {
      const ContactRecord& r = pass.records[c];
      const std::uint32_t i = r.pair.i;
      const std::uint32_t j = r.pair.j;
      bool apart = false;
      if (j < pass.n) {
        const double dx = x[j] - x[i];
        const double dy = y[j] - y[i];
        const double reach = radius[i] + radius[j];
        apart = dx * dx + dy * dy >= reach * reach;
      } else {
        const Aabb& box = pass.walls[j - pass.n].box;
        const double xi = x[i];
        const double yi = y[i];
        const double ri = radius[i];
        apart = xi + ri < box.min_x || xi - ri > box.max_x || yi + ri < box.min_y ||
                yi - ri > box.max_y;
      }
      if (apart) {
        if (r.touching) end_contact(pass, c);
        continue;
      }
      const ContactFault f = evaluate_contact(pass, c);
      if (f != ContactFault::kNone && c < result.first_fault) {
        result.first_fault = c;
        result.fault = f;
      }
    }
  });
  const MemberResult* first = &member_results_[0];
  for (const MemberResult& r : member_results_) {
    if (r.first_fault < first->first_fault) first = &r;
  }
  if (first->first_fault < count) report_fault(first->first_fault, first->fault);

  // The forces on each body, summed in contact order (as one pass over the contacts would).
  const double* inverse_mass = inverse_mass_.data();
  const double* inverse_inertia = inverse_inertia_.data();
  double* ax = acceleration_.data();
  double* ay = ax + n;
  double* alpha = ay + n;
  const double* v = velocity_.data();
  const std::uint32_t* offset = incidence_offset_.data();
  const std::uint32_t* incidence = incidence_.data();
  const auto* load_bytes = reinterpret_cast<const unsigned char*>(loads_.data());
  team.run([&](int m) {
    // Copies: through the references GCC reloaded both for every body.
    const unsigned char* const bytes = load_bytes;
    const std::uint32_t* const entries = incidence;
    const IndexRange r = owned_bodies(m);
    double sum = 0.0;
    for (std::size_t b = r.begin; b < r.end; ++b) {
      double fx = 0.0;
      double fy = 0.0;
      double torque = 0.0;
      const std::uint32_t last = offset[b + 1];
      for (std::uint32_t e = offset[b]; e < last; ++e) {
        const auto& load = *reinterpret_cast<const ContactLoad*>(bytes + entries[e]);
        fx += load.fx;
        fy += load.fy;
        torque += load.torque;
      }
      ax[b] = fx * inverse_mass[b] + gravity.x;
      ay[b] = fy * inverse_mass[b] + gravity.y;
      alpha[b] = torque * inverse_inertia[b];
      sum += ax[b] + ay[b] + alpha[b] + v[b] + v[n + b] + v[2 * n + b];
    }
    member_results_[static_cast<std::size_t>(m)].sum = sum;
  });
  // One check per step: a NaN or infinity anywhere propagates into the sums.
  double sum = 0.0;
  for (const MemberResult& r : member_results_) sum += r.sum;
  if (!std::isfinite(sum)) report_non_finite();
}

void World::report_non_finite() const {
  const std::size_t n = shape_of_body_.size();
  for (std::size_t c = 0; c < 3 * n; ++c) {
    if (!std::isfinite(acceleration_[c]) || !std::isfinite(state_.r[0][c]) ||
        !std::isfinite(velocity_[c])) {
      std::ostringstream m;
      m << "the state of grain " << c % n
        << " became non-finite at t = " << format_time(time_ + config_.time_step)
        << " s: the integration is unstable (reduce time_step)";
      throw SimulationError(m.str());
    }
  }
  // The sum overflowed although every term is finite.
  throw SimulationError("accelerations overflow at t = " + format_time(time_ + config_.time_step) +
                        " s: the integration is unstable");
}

void World::prepare_broad_phase() {
  const std::size_t n = shape_of_body_.size();
  velocity_.assign(3 * n, 0.0);
  acceleration_.assign(3 * n, 0.0);
  double smallest = std::numeric_limits<double>::infinity();
  for (double r : radius_) smallest = std::min(smallest, r);
  std::vector<Aabb> wall_boxes;
  for (const Wall& wl : walls_) wall_boxes.push_back(wl.box);
  broad_phase_.reset(radius_, wall_boxes,
                     n > 0 ? config_.broad_phase_margin_fraction * smallest : 0.0);
  contacts_.clear();
}

World::Snapshot World::snapshot() const {
  Snapshot s;
  s.state = state_;
  const std::size_t n = shape_of_body_.size();
  if (stride_ != n) {  // not stepped yet: hand out the compact layout
    World compact = *this;
    compact.relayout(n);
    s.state = compact.state_;
  }
  s.time = time_;
  s.steps = steps_;
  for (const ContactRecord& c : contacts_) {
    if (c.touching) s.histories.emplace_back(c.pair, c.history);
  }
  return s;
}

void World::restore(const Snapshot& snapshot) {
  const std::size_t n = shape_of_body_.size();
  if (snapshot.state.size() != 3 * n || snapshot.state.kind != state_.kind ||
      snapshot.state.time_step != state_.time_step) {
    throw std::invalid_argument(
        "the checkpoint does not fit this scene (body count, integrator or time step differ)");
  }
  state_ = snapshot.state;
  stride_ = n;
  time_ = snapshot.time;
  steps_ = snapshot.steps;
  prepare_broad_phase();
  update_vertices(0, n);
  update_contacts();
  // Give the touching pairs their springs back; both lists are sorted by pair.
  std::size_t h = 0;
  for (ContactRecord& c : contacts_) {
    while (h < snapshot.histories.size() && snapshot.histories[h].first.key() < c.pair.key()) ++h;
    if (h < snapshot.histories.size() && snapshot.histories[h].first.key() == c.pair.key()) {
      c.history = snapshot.histories[h].second;
      c.touching = true;
    }
  }
  initialized_ = true;
}

void World::initialize(Vec2 gravity) {
  const std::size_t n = shape_of_body_.size();
  if (stride_ != n) relayout(n);
  prepare_broad_phase();
  for (std::size_t c = 0; c < 3 * n; ++c) velocity_[c] = state_.r[1][c] / config_.time_step;
  update_vertices(0, n);
  update_contacts();
  compute_accelerations(gravity);
  set_acceleration(state_, acceleration_);
  initialized_ = true;
}

void World::step(Vec2 gravity) {
  if (!initialized_) initialize(gravity);
  const std::size_t n = shape_of_body_.size();
  ThreadTeam& team = *team_.team;
  // Each member advances and places its share of the bodies (x, y and angle of a body are
  // coordinates i, n + i and 2n + i).
  team.run([&](int m) {
    const IndexRange r = owned_bodies(m);
    for (std::size_t d = 0; d < 3; ++d) predict(state_, velocity_, d * n + r.begin, d * n + r.end);
    update_vertices(r.begin, r.end);
  });
  update_contacts();
  compute_accelerations(gravity);
  team.run([&](int m) {
    const IndexRange r = owned_bodies(m);
    for (std::size_t d = 0; d < 3; ++d) {
      correct(state_, acceleration_, d * n + r.begin, d * n + r.end);
    }
  });
  time_ += config_.time_step;
  ++steps_;
}

}  // namespace edwards
