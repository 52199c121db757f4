#pragma once
// Per-contact bookkeeping from first touch to separation (method.md §3.4), turned into a ContactEvent.
#include <algorithm>

#include "dem/contact/contact_kernel.hpp"
#include "dem/contact_event.hpp"

namespace millkin::dem {

struct ContactTrack {
  double t_first = 0.0, v_n = 0.0, m_eff = 0.0, f_max = 0.0, delta_max = 0.0, w_max = 0.0, e_diss = 0.0;
  bool active = false;
};

// Called every step the pair overlaps; t is the time of this force evaluation.
inline void track_contact(ContactTrack& tr, double t, double m_eff, const ContactOutput& out, double delta,
                          double dt) {
  if (!tr.active) {
    tr = ContactTrack{};
    tr.active = true;
    tr.t_first = t;
    tr.v_n = std::max(0.0, out.approach_speed);
    tr.m_eff = m_eff;
  }
  tr.f_max = std::max(tr.f_max, out.f_n);
  if (delta > tr.delta_max) {
    tr.delta_max = delta;
    tr.w_max = out.elastic_energy;
  }
  tr.e_diss += out.dissipation_power * dt;
}

inline ContactEvent finish_contact(ContactTrack& tr, ContactKind kind, std::int32_t a, std::int32_t b,
                                   std::int32_t class_a, std::int32_t class_b, double t_now) {
  tr.active = false;
  return ContactEvent{kind,       a,        b,         class_a,        class_b,  tr.t_first, t_now - tr.t_first,
                      tr.v_n,     tr.m_eff, tr.f_max,  tr.delta_max,   tr.w_max, tr.e_diss};
}

}  // namespace millkin::dem
