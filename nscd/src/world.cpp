// SPDX-License-Identifier: MIT
#include "grainflow/nscd/world.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "grainflow/core/errors.hpp"

namespace grainflow::nscd {

namespace {
void check_material(int id, int count, const char* what) {
  if (id < 0 || id >= count)
    throw InputError(std::string(what) + ": material " + std::to_string(id) + " is not declared (the World has " +
                     std::to_string(count) + " materials; call set_material_count first)");
}
}  // namespace

std::size_t World::add_sphere(const Vec3& centre, double r, double density, int material_id) {
  if (!(r > 0)) throw InputError("add_sphere: radius must be > 0, got " + std::to_string(r));
  if (!(density > 0)) throw InputError("add_sphere: density must be > 0, got " + std::to_string(density));
  check_material(material_id, material_count_, "add_sphere");
  const double m = 4.0 / 3.0 * std::numbers::pi * r * r * r * density;
  position.push_back(centre);
  velocity.push_back({});
  angular_velocity.push_back({});
  orientation.push_back({});
  radius.push_back(r);
  mass.push_back(m);
  inertia.push_back(0.4 * m * r * r);
  material.push_back(material_id);
  return position.size() - 1;
}

std::size_t World::add_plane(const Vec3& point, const Vec3& normal, int material_id) {
  const double n = norm(normal);
  if (!(n > 0)) throw InputError("add_plane: the normal must be non-zero");
  check_material(material_id, material_count_, "add_plane");
  planes.push_back({point, normal * (1.0 / n), material_id});
  return planes.size() - 1;
}

void World::set_material_count(int count, double mu_default) {
  if (count < 1) throw InputError("set_material_count: need at least one material, got " + std::to_string(count));
  if (!(mu_default >= 0)) throw InputError("set_material_count: friction must be >= 0");
  std::vector<double> table(static_cast<std::size_t>(count * count), mu_default);
  for (int a = 0; a < std::min(count, material_count_); ++a)
    for (int b = 0; b < std::min(count, material_count_); ++b)
      table[static_cast<std::size_t>(a * count + b)] = friction(a, b);
  friction_ = std::move(table);
  if (!rolling_.empty()) {
    std::vector<double> roll(static_cast<std::size_t>(count * count), 0.0);
    for (int a = 0; a < std::min(count, material_count_); ++a)
      for (int b = 0; b < std::min(count, material_count_); ++b)
        roll[static_cast<std::size_t>(a * count + b)] = rolling(a, b);
    rolling_ = std::move(roll);
  }
  material_count_ = count;
}

void World::set_friction(int a, int b, double mu) {
  check_material(a, material_count_, "set_friction");
  check_material(b, material_count_, "set_friction");
  if (!(mu >= 0)) throw InputError("set_friction: friction coefficient mu must be >= 0, got " + std::to_string(mu));
  friction_[static_cast<std::size_t>(a * material_count_ + b)] = mu;
  friction_[static_cast<std::size_t>(b * material_count_ + a)] = mu;
}

void World::set_rolling(int a, int b, double eta) {
  check_material(a, material_count_, "set_rolling");
  check_material(b, material_count_, "set_rolling");
  if (!(eta >= 0) || !std::isfinite(eta))
    throw InputError("set_rolling: rolling-resistance coefficient must be >= 0, got " + std::to_string(eta));
  if (rolling_.empty()) {
    if (eta == 0) return;
    rolling_.assign(static_cast<std::size_t>(material_count_ * material_count_), 0.0);
  }
  rolling_[static_cast<std::size_t>(a * material_count_ + b)] = eta;
  rolling_[static_cast<std::size_t>(b * material_count_ + a)] = eta;
}

double World::kinetic_energy() const {
  double e = 0;
  for (std::size_t i = 0; i < size(); ++i) e += mass[i] * norm2(velocity[i]) + inertia[i] * norm2(angular_velocity[i]);
  return 0.5 * e;
}

double World::potential_energy() const {
  double e = 0;
  for (std::size_t i = 0; i < size(); ++i) e -= mass[i] * dot(gravity, position[i]);
  return e;
}

}  // namespace grainflow::nscd
