#pragma once
// Per-contact bookkeeping from first touch to separation (method.md §3.4), turned into a ContactEvent.
#include <algorithm>

#include "dem/contact/contact_kernel.hpp"
#include "dem/contact_event.hpp"

namespace millkin::dem {

// The records (approach speed, m*, peaks) are single precision: they are outputs, read once when the
// contact ends, while a touching pair's track is read and written every step, so its size is memory traffic
// (40 bytes instead of 64; docs/dem.md "Scaling" has what it gained and what it changes). Double stay the time of
// first touch (an event's order and duration) and the dissipated energy, a sum over the contact's steps.
struct ContactTrack {
  double t_first = 0.0, e_diss = 0.0;
  float v_n = 0.0f, m_eff = 0.0f, f_max = 0.0f, delta_max = 0.0f, w_max = 0.0f;
  bool active = false;
};

// Called every step the pair overlaps; t is the time of this force evaluation.
inline void track_contact(ContactTrack& tr, double t, double m_eff, const ContactOutput& out, double delta,
                          double dt) {
  if (!tr.active) {
    tr = ContactTrack{};
    tr.active = true;
    tr.t_first = t;
    tr.v_n = static_cast<float>(std::max(0.0, out.approach_speed));
    tr.m_eff = static_cast<float>(m_eff);
  }
  tr.f_max = std::max(tr.f_max, static_cast<float>(out.f_n));
  // Compared as stored, so the peak overlap and the energy beside it come from the same step.
  if (const float d = static_cast<float>(delta); d > tr.delta_max) {
    tr.delta_max = d;
    tr.w_max = static_cast<float>(out.elastic_energy);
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
