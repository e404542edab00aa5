// SPDX-License-Identifier: MIT
#include "grainflow/nscd/contact_problem.hpp"

namespace grainflow::nscd {

void ContactProblem::clear_contacts() { resize_contacts(0); }

void ContactProblem::resize_contacts(std::size_t n) {
  kind.resize(n);
  body_a.resize(n);
  body_b.resize(n);
  frame.resize(n);
  lever_a.resize(n);
  lever_b.resize(n);
  obstacle_velocity.resize(n);
  delassus.resize(n);
  mu.resize(n);
  gap.resize(n);
  bias.resize(n);
  impulse.resize(n);
  rolling.clear();  // optional: the assembler fills them when some contact resists rolling
  rolling_impulse.clear();
  sweep_order.clear();
}

Vec3 local_velocity(const ContactProblem& p, std::size_t i) {
  const auto& [n, t1, t2] = p.frame[i];
  const auto b = static_cast<std::size_t>(p.body_b[i]);
  Vec3 u = p.velocity[b] - p.lever_b[i] * cross(p.angular_velocity[b], n) - p.obstacle_velocity[i];
  if (p.kind[i] == ContactKind::sphere_sphere) {
    const auto a = static_cast<std::size_t>(p.body_a[i]);
    u -= p.velocity[a] + p.lever_a[i] * cross(p.angular_velocity[a], n);
  }
  return {dot(u, n), dot(u, t1), dot(u, t2)};
}

Vec3 global_impulse(const ContactProblem& p, std::size_t i) {
  const auto& [n, t1, t2] = p.frame[i];
  const Vec3& r = p.impulse[i];
  return r.x * n + r.y * t1 + r.z * t2;
}

Vec3 obstacle_impulse(const ContactProblem& p, ContactKind kind, std::int32_t index) {
  Vec3 sum;
  for (std::size_t i = 0; i < p.contact_count(); ++i)
    if (p.kind[i] == kind && p.body_a[i] == index) sum -= global_impulse(p, i);
  return sum;
}

}  // namespace grainflow::nscd
