"""Rolling on a plane collider: an elastic disc (2D) or ball (3D) of radius R released at
rest on a plane collider inclined at θ, with Coulomb friction μ. Rigid-body references
(a cylinder, I = MR²/2; a ball, I = 2MR²/5):
- rolling without slip when μ ≥ tanθ/3 (disc) or (2/7) tanθ (ball): the center
  accelerates at (2/3) g sinθ (disc) or (5/7) g sinθ (ball) and ω R = v;
- sliding otherwise: a = g (sinθ − μ cosθ), ω R = (μ g cosθ / (I/MR²)) t < v.
The body is stiff (E = 5 MPa against ρ g R ≈ 500 Pa: strains ~1e-4), so deformation
changes these by much less than the tolerance. Measured: the acceleration along the
slope of the center of mass, fitted over 0.05 s ≤ t ≤ `until`, against the reference
(a / a_ref), and the spin ratio ω R / v at the end, ω = L / I from the particles' angular
momentum and inertia about the center of mass. Writes benchmarks/out/rolling.json.

With --scenes, the snowball scenes instead (snowball, snowball_3d, whose ball of packed
snow has R = 0.08 m on a slope with friction 0.6): the ball's spin ω against v / R
(rolling) every 0.1 s. Writes benchmarks/out/rolling_scenes.json.

    python benchmarks/rolling.py [--dim 2|3] [--scenes]
"""

from __future__ import annotations

import argparse
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402

import mlsrk  # noqa: E402
from _common import commit, write_json  # noqa: E402

G = 9.81


def reference(dim, mu, theta):
    """(acceleration, rolls) of the rigid disc (2D) or ball (3D)."""
    k = 0.5 if dim == 2 else 0.4  # I / (M R²)
    s, c = np.sin(theta), np.cos(theta)
    if mu >= k / (1.0 + k) * np.tan(theta):
        return G * s / (1.0 + k), True
    return G * (s - mu * c), False


def spin(x, u, m, dim):
    """Center velocity, and the angular velocity about the center of mass (2D: the scalar
    ω_z; 3D: the vector L / I solved with the particles' inertia tensor)."""
    xc = np.average(x, axis=0, weights=m)
    vc = np.average(u, axis=0, weights=m)
    r, w = x - xc, u - vc
    if dim == 2:
        L = np.sum(m * (r[:, 0] * w[:, 1] - r[:, 1] * w[:, 0]))
        return vc, L / np.sum(m * np.sum(r * r, axis=1))
    L = np.sum(m[:, None] * np.cross(r, w), axis=0)
    inertia = np.einsum("i,ij,ik->jk", m, r, r)
    inertia = np.trace(inertia) * np.eye(3) - inertia
    return vc, np.linalg.solve(inertia, L)


def run(mu, theta_deg=20.0, dim=2, radius=0.05, dx=0.005, until=0.3, contact="separate",
        threads=1, youngs_modulus=5e6, **solver):
    """The body starts at rest touching the plane (its center R + dx/2 above it), at the
    top of a slope y = y0 − tanθ x (the plane's normal (sinθ, cosθ))."""
    theta = np.radians(theta_deg)
    s, c = np.sin(theta), np.cos(theta)
    length = 0.5 * reference(dim, mu, theta)[0] * until ** 2 + 6 * radius
    down = np.array([c, -s])                      # along the slope, downhill
    normal = np.array([s, c])
    top = np.array([0.02, 0.02 + (length + 0.1) * s + 3 * radius])  # a point of the plane
    x0 = top + 2 * radius * down + (radius + 0.5 * dx) * normal   # the body's center
    hi = [top[0] + (length + 0.1) * c, top[1] + 3 * radius]
    if dim == 3:
        w = 4 * radius
        plane = mlsrk.Plane((top[0], 0.0, top[1]), (normal[0], 0.0, normal[1]))
        center = (x0[0], 0.5 * w, x0[1])
        domain = ((0.0, 0.0, 0.0), (hi[0], w, hi[1]))
        down, normal = np.array([down[0], 0.0, down[1]]), np.array([normal[0], 0.0, normal[1]])
    else:
        plane = mlsrk.Plane(tuple(top), tuple(normal))
        center = tuple(x0)
        domain = ((0.0, 0.0), tuple(hi))
    sim = mlsrk.Simulation(dim, dx, domain, walls="separate", threads=threads, **solver)
    sim.add_collider(plane, contact=contact, friction=mu)
    body = mlsrk.NeoHookean(density=1000.0, youngs_modulus=youngs_modulus, poisson_ratio=0.3)
    sim.add(mlsrk.Sphere(center, radius), body)
    ts, vs, omegas = [], [], []
    t0 = time.perf_counter()
    while sim.time < until - 1e-12:
        sim.advance(min(until, sim.time + 0.01))
        vc, om = spin(sim.positions, sim.velocities, sim.masses, dim)
        # rolling downhill turns the body clockwise about the axis out of the plane (z in
        # 2D, −y in 3D): ω R along the slope is −ω_z R (2D) or ω_y R (3D)
        ts.append(sim.time)
        vs.append(float(vc @ down))
        omegas.append(float(-om if dim == 2 else om[1]))
    ts, vs, omegas = map(np.array, (ts, vs, omegas))
    sel = ts >= 0.05 - 1e-12
    accel = np.polyfit(ts[sel], vs[sel], 1)[0]
    a_ref, rolls = reference(dim, mu, theta)
    k = 0.5 if dim == 2 else 0.4
    spin_ref = 1.0 if rolls else mu * G * c / k * until / vs[-1]
    rec = dict(case="rolling", dim=dim, particles=sim.num_particles, steps=sim.steps, threads=threads,
               wall_seconds=time.perf_counter() - t0, mu=mu, theta_deg=theta_deg, radius=radius,
               spacing=dx, youngs_modulus=youngs_modulus, contact=contact, rolls=bool(rolls),
               metric="fitted acceleration / reference", ratio=float(accel / a_ref),
               acceleration=float(accel), reference=float(a_ref),
               spin_ratio=float(omegas[-1] * radius / vs[-1]), spin_ratio_reference=float(spin_ref),
               omega=float(omegas[-1]), speed=float(vs[-1]), commit=commit())
    print(f"{dim}D θ {theta_deg}° μ {mu} ({'rolls' if rolls else 'slides'}) R/dx {radius / dx:.0f}: "
          f"a = {accel:.3f} m/s² against {a_ref:.3f} (ratio {rec['ratio']:.3f}); "
          f"ωR/v = {rec['spin_ratio']:.3f} against {spin_ref:.3f} (ω = {omegas[-1]:.2f} rad/s, "
          f"v = {vs[-1]:.3f} m/s)", flush=True)
    return rec


def cases():
    # 20°: rolling needs μ ≥ 0.121 (disc), 0.104 (ball)
    two = [dict(mu=mu) for mu in (0.0, 0.05, 0.1, 0.2, 0.4)] + [
        dict(mu=0.4, theta_deg=30.0), dict(mu=0.4, dx=0.0025), dict(mu=0.05, dx=0.0025),
        dict(mu=0.4, contact="slip")]
    three = [dict(mu=mu, dim=3, dx=0.01, radius=0.05) for mu in (0.05, 0.4)]
    return two + three


def scene(name, radius=0.08, threads=1, every=0.1):
    """The ball of a snowball scene (the material "packed_snow"): its speed along the slope,
    its spin ω (about the axis of rolling) and ω R / v over time."""
    from mlsrk import scenes
    sc = scenes.load(name)
    sim = sc.build(resolution=1.0, threads=threads)
    ball = sc.material_names().index("packed_snow")
    dim = sim.dim
    normal = np.array([0.342, 0.940]) / np.linalg.norm([0.342, 0.940])
    down = np.array([normal[1], -normal[0]])
    if dim == 3:
        down = np.array([down[0], 0.0, down[1]])
    t0 = time.perf_counter()
    rows = []
    while sim.time < sc.end_time - 1e-9:
        sim.advance(min(sc.end_time, sim.time + every))
        sel = sim.material_ids == ball
        vc, om = spin(sim.positions[sel], sim.velocities[sel], sim.masses[sel], dim)
        v, w = float(vc @ down), float(-om if dim == 2 else om[1])
        rows.append(dict(time=round(sim.time, 6), speed=v, omega=w, rolling_omega=v / radius,
                         spin_ratio=w * radius / v if v else 0.0))
        print(f"{name} t = {sim.time:.2f} s: v = {v:.3f} m/s, ω = {w:.2f} rad/s, v/R = {v / radius:.2f} "
              f"rad/s, ωR/v = {rows[-1]['spin_ratio']:.3f}", flush=True)
    return dict(case="rolling_scene", scene=name, dim=dim, particles=sim.num_particles, steps=sim.steps,
                threads=threads, wall_seconds=time.perf_counter() - t0, radius=radius,
                metric="spin ratio ω R / v (1 = rolling)", samples=rows, commit=commit())


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dim", type=int, choices=(2, 3), default=None, help="only this dimension")
    ap.add_argument("--scenes", action="store_true", help="the snowball scenes instead")
    args = ap.parse_args(argv)
    if args.scenes:
        names = [n for d, n in ((2, "snowball"), (3, "snowball_3d")) if args.dim in (None, d)]
        print("wrote", write_json("rolling_scenes.json", [scene(n) for n in names]))
        return
    records = [run(**c) for c in cases() if args.dim is None or c.get("dim", 2) == args.dim]
    print("wrote", write_json("rolling.json", records))


if __name__ == "__main__":
    main()
