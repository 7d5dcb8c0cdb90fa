#include "engine/dynamics/world.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "engine/geometry/polygon.h"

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

World::World(const WorldConfig& config) : config_(config) {
  if (!(config.time_step > 0.0) || !std::isfinite(config.time_step)) {
    throw std::invalid_argument("time_step must be a finite number > 0");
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
  const double a = angle(i);
  const double c = std::cos(a);
  const double sn = std::sin(a);
  out.resize(s.vertices.size());
  for (std::size_t k = 0; k < s.vertices.size(); ++k) out[k] = x + rotate(s.vertices[k], c, sn);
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
      consider(p.characteristic_length, p.normal_mass,
               std::min(sa.shortest_edge, sb.shortest_edge), name(sa) + " on " + name(sb));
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
  auto consider = [&](const GrainShape& body, const PairParameters& p, double edge,
                      const std::string& partner) {
    const double tangential = std::sqrt(k_t * p.tangential_mass);
    const double normal = m.damping * std::sqrt(m.young_modulus * p.normal_mass) * edge /
                          p.characteristic_length;
    const double rotation = contacts * tangential * body.circumradius * body.circumradius /
                            body.inertia;
    const double translation = 0.5 * contacts * std::max(normal, tangential) / body.mass;
    const double rate = std::max(rotation, translation);
    if (rate > best.per_second) {
      std::ostringstream o;
      o << "a grain " << name(body) << " with " << contacts << " contacts on grains "
        << partner << " (" << (rotation >= translation ? "rotation" : "translation") << ")";
      best = DampingRate{rate, o.str()};
    }
  };
  for (const GrainShape& a : shapes_) {
    for (const GrainShape& b : shapes_) {
      consider(a,
               grain_pair_parameters(a.circumradius, a.mass, a.inertia, b.circumradius, b.mass,
                                     b.inertia),
               std::min(a.shortest_edge, b.shortest_edge), name(b));
    }
  }
  return best;
}

std::span<const Vec2> World::vertices_of(std::uint32_t i) const {
  return {world_vertices_.data() + vertex_offset_[i], vertex_count_[i]};
}

void World::update_vertices() {
  const std::size_t n = shape_of_body_.size();
  const double* x = state_.r[0].data();
  const double* y = x + n;
  const double* a = y + n;
  for (std::size_t i = 0; i < n; ++i) {
    const double c = std::cos(a[i]);
    const double s = std::sin(a[i]);
    const Vec2 centre{x[i], y[i]};
    const std::vector<Vec2>& local = shapes_[shape_of_body_[i]].vertices;
    Vec2* out = world_vertices_.data() + vertex_offset_[i];
    for (std::size_t k = 0; k < local.size(); ++k) out[k] = centre + rotate(local[k], c, s);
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
      contacts_scratch_.push_back(c);
    }
  }
  contacts_.swap(contacts_scratch_);
}

PairCoefficients World::coefficients_of(const BodyPair& p) const {
  const GrainShape& a = shapes_[shape_of_body_[p.i]];
  if (p.j >= shape_of_body_.size()) {
    return pair_coefficients(config_.material,
                             wall_pair_parameters(a.circumradius, a.mass, a.inertia));
  }
  const GrainShape& b = shapes_[shape_of_body_[p.j]];
  return pair_coefficients(config_.material,
                           grain_pair_parameters(a.circumradius, a.mass, a.inertia,
                                                 b.circumradius, b.mass, b.inertia));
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

void World::compute_accelerations(Vec2 gravity) {
  const std::size_t n = shape_of_body_.size();
  const double* x = state_.r[0].data();
  const double* y = x + n;
  const double* vx = velocity_.data();
  const double* vy = vx + n;
  const double* w = vy + n;
  double* fx = acceleration_.data();
  double* fy = fx + n;
  double* torque = fy + n;
  std::fill(acceleration_.begin(), acceleration_.end(), 0.0);
  const ContactMaterial& material = config_.material;
  const double dt = config_.time_step;

  for (ContactRecord& c : contacts_) {
    const std::uint32_t i = c.pair.i;
    const std::uint32_t j = c.pair.j;
    const bool wall = j >= n;
    const Vec2 xi{x[i], y[i]};
    Vec2 xj;
    Overlap ov;
    if (!wall) {
      xj = Vec2{x[j], y[j]};
      const double reach = radius_[i] + radius_[j];
      if (length_squared(xj - xi) >= reach * reach) {
        c.touching = false;
        c.history = ContactHistory{};
        continue;
      }
      ov = convex_overlap(vertices_of(i), vertices_of(j), c.cache);
    } else {
      const Wall& wl = walls_[j - n];
      const double r = radius_[i];
      if (xi.x + r < wl.box.min_x || xi.x - r > wl.box.max_x || xi.y + r < wl.box.min_y ||
          xi.y - r > wl.box.max_y) {
        c.touching = false;
        c.history = ContactHistory{};
        continue;
      }
      xj = wl.centre;
      ov = convex_overlap(vertices_of(i), wl.vertices, c.cache);
    }
    if (ov.contained) {
      std::ostringstream m;
      m << "grain " << i << " lies wholly inside " << (wall ? "wall " : "grain ")
        << (wall ? j - n : j) << " at t = " << format_time(time_ + dt)
        << " s: grains must not be placed inside each other";
      throw SimulationError(m.str());
    }
    const Vec2 chord = ov.c2 - ov.c1;
    const double line_length = length(chord);
    if (!(ov.area > 0.0) || ov.crossings < 2 || !(line_length > 0.0)) {
      c.touching = false;
      c.history = ContactHistory{};
      continue;
    }
    const double smaller_area =
        wall ? shapes_[shape_of_body_[i]].area
             : std::min(shapes_[shape_of_body_[i]].area, shapes_[shape_of_body_[j]].area);
    if (ov.area > config_.max_overlap_fraction * smaller_area) {
      std::ostringstream m;
      m << "grain " << i << " and " << (wall ? "wall " : "grain ") << (wall ? j - n : j)
        << " overlap by " << 100.0 * ov.area / smaller_area
        << " % of the smaller grain's area at t = " << format_time(time_ + dt)
        << " s: the integration is unstable (time step too large for the impact speeds?)";
      throw SimulationError(m.str());
    }
    Vec2 normal = (1.0 / line_length) * perp(chord);
    if (dot(normal, xj - xi) < 0.0) normal = -normal;
    const Vec2 tangent = perp(normal);
    const Vec2 s = 0.5 * (ov.c1 + ov.c2);
    const Vec2 arm_i = s - xi;
    Vec2 v_rel = Vec2{vx[i], vy[i]} + w[i] * perp(arm_i);
    if (!wall) v_rel -= Vec2{vx[j], vy[j]} + w[j] * perp(s - xj);
    const ContactKinematics k{ov.area, line_length, dot(v_rel, normal), dot(v_rel, tangent)};
    const ContactForce f = contact_force(material, c.coefficients, k, dt, c.history);
    c.touching = true;
    c.overlap_area = ov.area;
    c.point = s;
    c.normal = normal;
    c.force = f;
    // Force on i; j gets the opposite.
    const Vec2 force_i = -f.normal * normal - f.tangential * tangent;
    fx[i] += force_i.x;
    fy[i] += force_i.y;
    torque[i] += cross(arm_i, force_i);
    if (!wall) {
      fx[j] -= force_i.x;
      fy[j] -= force_i.y;
      torque[j] -= cross(s - xj, force_i);
    }
  }

  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    fx[i] = fx[i] * inverse_mass_[i] + gravity.x;
    fy[i] = fy[i] * inverse_mass_[i] + gravity.y;
    torque[i] *= inverse_inertia_[i];
    sum += fx[i] + fy[i] + torque[i];
  }
  for (double v : velocity_) sum += v;
  // One check per step: a NaN or infinity anywhere propagates into the sum.
  if (!std::isfinite(sum)) report_non_finite();
}

void World::report_non_finite() const {
  const std::size_t n = shape_of_body_.size();
  for (std::size_t c = 0; c < 3 * n; ++c) {
    if (!std::isfinite(acceleration_[c]) || !std::isfinite(state_.r[0][c]) ||
        !std::isfinite(velocity_[c])) {
      std::ostringstream m;
      m << "the state of grain " << c % n << " became non-finite at t = "
        << format_time(time_ + config_.time_step)
        << " s: the integration is unstable (reduce time_step)";
      throw SimulationError(m.str());
    }
  }
  // The sum overflowed although every term is finite.
  throw SimulationError("accelerations overflow at t = " +
                        format_time(time_ + config_.time_step) + " s: the integration is unstable");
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
  update_vertices();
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
  update_vertices();
  update_contacts();
  compute_accelerations(gravity);
  set_acceleration(state_, acceleration_);
  initialized_ = true;
}

void World::step(Vec2 gravity) {
  if (!initialized_) initialize(gravity);
  predict(state_, velocity_);
  update_vertices();
  update_contacts();
  compute_accelerations(gravity);
  correct(state_, acceleration_);
  time_ += config_.time_step;
  ++steps_;
}

}  // namespace edwards
