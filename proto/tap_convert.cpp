#include "proto/tap_convert.h"

#include <array>

namespace edwards::convert {

void to_proto(const TapRecord& t, v1::Tap* out) {
  out->set_tap(t.tap);
  out->set_phi(t.phi);
  out->set_phi_left(t.phi_left);
  out->set_phi_right(t.phi_right);
  out->set_kinetic_energy(t.kinetic_energy);
  out->set_at_rest(t.at_rest);
  if (t.stress) {
    v1::Stress* s = out->mutable_stress();
    s->set_sxx((*t.stress)[0]);
    s->set_sxy((*t.stress)[1]);
    s->set_syx((*t.stress)[2]);
    s->set_syy((*t.stress)[3]);
  }
  if (t.segregation) {
    v1::SegregationProfile* p = out->mutable_segregation();
    p->mutable_heights()->Add(t.segregation->heights.begin(), t.segregation->heights.end());
    p->mutable_small_below()->Add(t.segregation->small_below.begin(),
                                  t.segregation->small_below.end());
    p->mutable_large_below()->Add(t.segregation->large_below.begin(),
                                  t.segregation->large_below.end());
  }
  out->set_time(t.time);
  out->set_steps(static_cast<std::int64_t>(t.steps));
  out->set_relaxation_time(t.relaxation_time);
}

TapRecord to_record(const v1::Tap& t) {
  TapRecord r;
  r.tap = t.tap();
  r.phi = t.phi();
  r.phi_left = t.phi_left();
  r.phi_right = t.phi_right();
  r.kinetic_energy = t.kinetic_energy();
  r.at_rest = t.at_rest();
  if (t.has_stress()) {
    r.stress = std::array<double, 4>{t.stress().sxx(), t.stress().sxy(), t.stress().syx(),
                                     t.stress().syy()};
  }
  if (t.has_segregation()) {
    const v1::SegregationProfile& p = t.segregation();
    r.segregation = SegregationProfile{{p.heights().begin(), p.heights().end()},
                                       {p.small_below().begin(), p.small_below().end()},
                                       {p.large_below().begin(), p.large_below().end()}};
  }
  r.time = t.time();
  r.steps = static_cast<std::uint64_t>(t.steps());
  r.relaxation_time = t.relaxation_time();
  return r;
}

}  // namespace edwards::convert
