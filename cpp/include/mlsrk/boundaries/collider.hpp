#pragma once
// Colliders given by signed distance (negative inside the obstacle), static or moving
// with a prescribed velocity, and the velocity conditions they impose on particles in
// contact (docs/design.md §6, pass 6 of §9): sticky, slip, or separating. Their Coulomb
// friction acts per contact patch (Solver::coulomb_friction), not here.
#include <algorithm>
#include <cmath>

#include "mlsrk/core/periodic_box.hpp"
#include "mlsrk/core/types.hpp"

namespace mlsrk {

enum class ColliderShape : int { Plane = 0, Box = 1, Sphere = 2, Cylinder = 3 };
enum class Contact : int { Sticky = 0, Slip = 1, Separate = 2 };

template <int Dim>
struct Collider {
  ColliderShape shape = ColliderShape::Plane;
  Contact contact = Contact::Separate;
  double friction = 0.0;      // Coulomb coefficient μ (per contact patch, coulomb_friction)
  bool inside_out = false;    // particles live inside the shape (a container)
  Vec<Dim> center = Vec<Dim>::Zero();    // plane point / box, sphere, cylinder center
  Vec<Dim> normal = Vec<Dim>::UnitY();   // plane normal (unit)
  Vec<Dim> half = Vec<Dim>::Ones();      // box half extents
  double radius = 1.0;                   // sphere / cylinder radius
  double half_height = 1.0;              // cylinder (3D) half height along `axis`
  int axis = Dim - 1;                    // cylinder axis
  Vec<Dim> velocity = Vec<Dim>::Zero();  // prescribed translation velocity

  // Signed distance φ(x) and outward unit normal ∇φ.
  double distance(const Vec<Dim>& x, Vec<Dim>& n) const {
    double phi = 0.0;
    const Vec<Dim> d = x - center;
    switch (shape) {
      case ColliderShape::Plane:
        n = normal;
        phi = d.dot(normal);
        break;
      case ColliderShape::Sphere: {
        const double r = d.norm();
        n = r > 0.0 ? Vec<Dim>(d / r) : Vec<Dim>(Vec<Dim>::UnitY());
        phi = r - radius;
        break;
      }
      case ColliderShape::Box:
        phi = box_distance(d, half, n);
        break;
      case ColliderShape::Cylinder: {
        if (Dim == 2) {  // a disk
          const double r = d.norm();
          n = r > 0.0 ? Vec<Dim>(d / r) : Vec<Dim>(Vec<Dim>::UnitY());
          phi = r - radius;
          break;
        }
        // 3D: intersection of an infinite cylinder and a slab along `axis`.
        Vec<Dim> radial = d;
        radial[axis] = 0.0;
        const double r = radial.norm();
        const double dr = r - radius, dz = std::abs(d[axis]) - half_height;
        Vec<Dim> nr = r > 0.0 ? Vec<Dim>(radial / r) : Vec<Dim>(Vec<Dim>::Zero());
        Vec<Dim> nz = Vec<Dim>::Zero();
        nz[axis] = d[axis] >= 0.0 ? 1.0 : -1.0;
        if (dr > 0.0 && dz > 0.0) {
          phi = std::hypot(dr, dz);
          n = (dr * nr + dz * nz) / phi;
        } else if (dr > dz) {
          phi = dr;
          n = nr;
        } else {
          phi = dz;
          n = nz;
        }
        break;
      }
    }
    if (inside_out) {
      phi = -phi;
      n = -n;
    }
    return phi;
  }

  // Imposes the normal contact condition on velocity u of a particle at contact normal n
  // (frictionless: per particle, a friction from the particle's own normal velocity
  // ignores the body's weight, which the obstacle carries through the mirror ghosts).
  // pin = false turns a sticky obstacle's condition into the separating one (fluids, whose
  // no-slip is carried by the sticky image's reversed velocity, wall_ghosts.hpp).
  Vec<Dim> apply(const Vec<Dim>& u, const Vec<Dim>& n, bool pin = true) const {
    if (contact == Contact::Sticky && pin) return velocity;
    const Vec<Dim> rel = u - velocity;
    const double vn = rel.dot(n);
    if (contact != Contact::Slip && vn >= 0.0) return u;  // separating, moving away: free
    return velocity + (rel - vn * n);
  }

  void advance(double dt) { center += velocity * dt; }

 private:
  static double box_distance(const Vec<Dim>& d, const Vec<Dim>& half, Vec<Dim>& n) {
    const Vec<Dim> q = d.cwiseAbs() - half;
    Vec<Dim> sign;
    for (int k = 0; k < Dim; ++k) sign[k] = d[k] >= 0.0 ? 1.0 : -1.0;
    const Vec<Dim> outside = q.cwiseMax(0.0);
    const double out = outside.norm();
    if (out > 0.0) {
      n = outside.cwiseProduct(sign) / out;
      return out;
    }
    int k_max = 0;
    for (int k = 1; k < Dim; ++k)
      if (q[k] > q[k_max]) k_max = k;
    n = Vec<Dim>::Zero();
    n[k_max] = sign[k_max];
    return q[k_max];
  }
};

// The domain's walls: a container box whose periodic axes have no walls.
template <int Dim>
struct DomainWalls {
  PeriodicBox<Dim> box;
  Contact contact = Contact::Separate;
  double friction = 0.0;
  bool enabled = true;

  // Distance to the nearest wall (positive inside) and its inward normal.
  double distance(const Vec<Dim>& x, Vec<Dim>& n) const {
    double best = 1e300;
    n = Vec<Dim>::Zero();
    for (int k = 0; k < Dim; ++k) {
      if (box.periodic[k]) continue;
      const double dlo = x[k] - box.lo[k], dhi = box.hi[k] - x[k];
      if (dlo < best) {
        best = dlo;
        n = Vec<Dim>::Zero();
        n[k] = 1.0;
      }
      if (dhi < best) {
        best = dhi;
        n = Vec<Dim>::Zero();
        n[k] = -1.0;
      }
    }
    return best;
  }
  Collider<Dim> as_collider() const {
    Collider<Dim> c;
    c.contact = contact;  // the friction is the walls' patches' (coulomb_friction)
    return c;
  }
};

}  // namespace mlsrk
