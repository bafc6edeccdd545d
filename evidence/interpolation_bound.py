"""How close interpolations of a closed captured case's keys come to its true in-betweens, whatever the
method: a bound on what any key interpolation can reach, next to ours.

    PYTHONPATH=.:python /usr/bin/python3 -m evidence.interpolation_bound [--datasets PATH] [--search N]

For each gallop case (cases.gallop_cases), five schemes of weights over the keys in their cyclic order,
each applied twice: to the keys' positions (vertex space, as Blender blends shape keys) and to their
lengths and angles, reconstructed by a ShapeManifold in fast mode (sample_weights):

  catmull_rom       uniform Catmull-Rom, 4 keys per step, C1 (Blender's KEY_CATMULL_ROM)
  sequence          KeyframeSequence's weights (ours, but for what two keys agree on), 4 keys per step, C2
  quintic_5point    the same quintic with 5-point derivative stencils, 6 keys per step, C2
  lagrange_6point   the quintic polynomial through 6 keys, 6 keys per step, C0
  periodic_spline   the interpolating periodic cubic spline, every key in every step, C2

Then the best any fixed local scheme can do: one weight vector per phase of a step over the 4 (or 6)
keys around it, the same for every step and mirrored in time (phase k over keys i - 1 .. i + 2 is phase
m - k over the same keys reversed), fitted in least squares to the true frames themselves
(fitted_scheme_weights). It knows the answer, so no scheme of that kind does better on this case:

  fitted_4keys      fitted to the truth, 4 keys per step
  fitted_6keys      fitted to the truth, 6 keys per step

With --search N, also the 4-key scheme whose reconstructed frames come closest to the truth: N evaluations of
a Nelder-Mead search (scipy) over the same weights, started at fitted_4keys, each evaluation a
reconstruction of every frame (about a second on the gallop):

  searched_4keys    fitted to the truth through our reconstruction, 4 keys per step

Printed: the RMS distance to the true frames over the diagonal (measures.ground_truth_distance) and its
ratio to vertex-space Catmull-Rom's.
"""

import argparse
import pathlib

import numpy as np

import shape_manifold as sm

from . import cases as evidence_cases
from .measures import ground_truth_distance
from .methods import topology_of
from .run import DATASETS

SCHEMES = ("catmull_rom", "sequence", "quintic_5point", "lagrange_6point", "periodic_spline")
FITTED_OFFSETS = {"fitted_4keys": (-1, 0, 1, 2), "fitted_6keys": (-2, -1, 0, 1, 2, 3)}


def _quintic_hermite(t, first, second):
    """Weights of keys i - 2 .. i + 3 at t of step i: quintic Hermite with the derivative stencils `first`
    and `second` (5 taps over keys k - 2 .. k + 2) at keys i and i + 1."""
    t2, t3, t4, t5 = t**2, t**3, t**4, t**5
    h0, h1 = 1 - 10 * t3 + 15 * t4 - 6 * t5, 10 * t3 - 15 * t4 + 6 * t5
    d0, d1 = t - 6 * t3 + 8 * t4 - 3 * t5, -4 * t3 + 7 * t4 - 3 * t5
    s0, s1 = 0.5 * (t2 - 3 * t3 + 3 * t4 - t5), 0.5 * (t3 - 2 * t4 + t5)
    weights = np.zeros(6)
    weights[2] += h0
    weights[3] += h1
    weights[0:5] += d0 * first + s0 * second
    weights[1:6] += d1 * first + s1 * second
    return weights


def _lagrange(t, nodes):
    """Weights of the Lagrange polynomial through keys at `nodes` (offsets from key i) at t."""
    return np.array([np.prod([(t - m) / (k - m) for m in nodes if m != k]) for k in nodes])


def local_weights(scheme, t):
    """Weights of keys i - 2 .. i + 3 at t in [0, 1) of step i, for the local schemes."""
    if scheme == "catmull_rom":
        return np.array([0, -0.5 * t**3 + t**2 - 0.5 * t, 1.5 * t**3 - 2.5 * t**2 + 1, -1.5 * t**3 + 2 * t**2 + 0.5 * t,
                         0.5 * t**3 - 0.5 * t**2, 0])
    if scheme == "sequence":
        return _quintic_hermite(t, np.array([0, -0.5, 0, 0.5, 0]), np.array([0, 1, -2, 1, 0]))
    if scheme == "quintic_5point":
        return _quintic_hermite(t, np.array([1, -8, 0, 8, -1]) / 12, np.array([-1, 16, -30, 16, -1]) / 12)
    if scheme == "lagrange_6point":
        return _lagrange(t, (-2, -1, 0, 1, 2, 3))
    raise ValueError(f"unknown local scheme {scheme!r}; known: {SCHEMES[:-1]}")


def periodic_spline_weights(key_count, frames_per_step):
    """(key_count * frames_per_step, key_count) weights of the interpolating periodic cubic spline
    through key_count keys, frames_per_step samples a step (its second derivatives M solve
    M_{i-1} + 4 M_i + M_{i+1} = 6 (p_{i+1} - 2 p_i + p_{i-1}))."""
    m = key_count
    tridiagonal = 4 * np.eye(m) + np.roll(np.eye(m), 1, axis=1) + np.roll(np.eye(m), -1, axis=1)
    second = 6 * (np.roll(np.eye(m), 1, axis=1) - 2 * np.eye(m) + np.roll(np.eye(m), -1, axis=1))
    curvature = np.linalg.solve(tridiagonal, second)
    rows = []
    for i in range(m):
        for k in range(frames_per_step):
            t = k / frames_per_step
            row = np.zeros(m)
            row[i] += 1 - t
            row[(i + 1) % m] += t
            row += ((1 - t) ** 3 - (1 - t)) / 6 * curvature[i] + (t**3 - t) / 6 * curvature[(i + 1) % m]
            rows.append(row)
    return np.array(rows)


def scheme_weights(scheme, key_count, frames_per_step):
    """(key_count * frames_per_step, key_count) weights over keys in cyclic order, row f at frame f."""
    if scheme == "periodic_spline":
        return periodic_spline_weights(key_count, frames_per_step)
    rows = np.zeros((key_count * frames_per_step, key_count))
    for i in range(key_count):
        for k in range(frames_per_step):
            for offset, weight in zip(range(-2, 4), local_weights(scheme, k / frames_per_step)):
                rows[i * frames_per_step + k, (i + offset) % key_count] += weight
    return rows


def _affine_least_squares(matrix, target):
    """The c with sum 1 that minimises |matrix c - target| (Lagrange multiplier on the sum)."""
    count = matrix.shape[1]
    system = np.zeros((count + 1, count + 1))
    system[:count, :count] = matrix.T @ matrix
    system[:count, count] = system[count, :count] = 1.0
    return np.linalg.lstsq(system, np.append(matrix.T @ target, 1.0), rcond=None)[0][:count]


def _add_symmetric_phase(weights, phase, offsets, row):
    """Adds `row` (weights over keys i + offsets) at `phase` of every step of the (n m, n) `weights`, and
    its mirror image in time (the same weights over keys i + 1 - offsets) at phase m - phase."""
    key_count = weights.shape[1]
    steps = len(weights) // key_count
    for i in range(key_count):
        for offset, weight in zip(offsets, row):
            weights[i * steps + phase, (i + offset) % key_count] += weight
            if 2 * phase != steps:
                weights[i * steps + steps - phase, (i + 1 - offset) % key_count] += weight


def fitted_scheme_weights(keys, truth, offsets):
    """(F, n) weights of the time-symmetric fixed scheme over keys i + offsets that comes closest to the
    truth in vertex space: keys (n, #V, 3) in cyclic order, truth (F, #V, 3) with F = n m frames, key i at
    frame i m. offsets must be symmetric about 1/2 (o and 1 - o both listed)."""
    keys, truth = np.asarray(keys, dtype=np.float64), np.asarray(truth, dtype=np.float64)
    n, offsets = len(keys), tuple(offsets)
    steps = len(truth) // n
    if len(truth) != n * steps or sorted(1 - o for o in offsets) != sorted(offsets):
        raise ValueError(f"{len(truth)} frames do not split into {n} steps, or offsets {offsets} are not symmetric")
    mirrored = [offsets.index(1 - o) for o in offsets]

    def around(i, order):
        return keys[[(i + offsets[j]) % n for j in order]].reshape(len(offsets), -1).T

    weights = np.zeros((len(truth), n))
    weights[::steps] = np.eye(n)
    for phase in range(1, steps // 2 + 1):
        blocks = [around(i, range(len(offsets))) for i in range(n)]
        targets = [truth[i * steps + phase].reshape(-1) for i in range(n)]
        if 2 * phase != steps:
            blocks += [around(i, mirrored) for i in range(n)]
            targets += [truth[i * steps + steps - phase].reshape(-1) for i in range(n)]
            shared = _affine_least_squares(np.vstack(blocks), np.concatenate(targets))
        else:
            # The middle phase is its own mirror image: weights equal on mirrored keys, fitted as half
            # as many doubled weights g (c_j = c_mirrored(j) = g / 2, sum g = 1).
            halves = [j for j in range(len(offsets)) if j < mirrored[j]]
            paired = np.vstack([block[:, halves] + block[:, [mirrored[j] for j in halves]] for block in blocks]) / 2
            doubled = _affine_least_squares(paired, np.concatenate(targets))
            shared = np.zeros(len(offsets))
            for g, j in zip(doubled, halves):
                shared[j] = shared[mirrored[j]] = g / 2
        _add_symmetric_phase(weights, phase, offsets, shared)
    return weights


FOUR_KEYS = (-1, 0, 1, 2)


def symmetric_scheme_parameters(weights, steps):
    """The free weights of a time-symmetric 4-key scheme (keys i - 1 .. i + 2, summing to 1), read off the
    rows of its first step: 3 per phase k < steps / 2, 1 at k = steps / 2 (a, 1/2 - a, 1/2 - a, a)."""
    weights = np.asarray(weights, dtype=np.float64)
    count = weights.shape[1]
    parameters = []
    for phase in range(1, steps // 2 + 1):
        row = [weights[phase, offset % count] for offset in FOUR_KEYS]
        parameters += row[:1] if 2 * phase == steps else row[:3]
    return np.array(parameters)


def symmetric_scheme_weights(parameters, key_count, steps):
    """(key_count * steps, key_count) weights of the time-symmetric 4-key scheme of
    symmetric_scheme_parameters(), over keys in cyclic order."""
    values = iter(np.asarray(parameters, dtype=np.float64))
    weights = np.zeros((key_count * steps, key_count))
    weights[::steps] = np.eye(key_count)
    for phase in range(1, steps // 2 + 1):
        if 2 * phase == steps:
            a = next(values)
            row = np.array([a, 0.5 - a, 0.5 - a, a])
        else:
            first = np.array([next(values) for _ in range(3)])
            row = np.append(first, 1.0 - first.sum())
        _add_symmetric_phase(weights, phase, FOUR_KEYS, row)
    return weights


def searched_scheme_weights(cost, start, key_count, steps, evaluations):
    """The time-symmetric 4-key scheme of least cost(weights) that a Nelder-Mead search of `evaluations`
    cost evaluations finds from the scheme `start` (weights of the same layout)."""
    from scipy.optimize import minimize  # only this search needs scipy

    result = minimize(lambda p: cost(symmetric_scheme_weights(p, key_count, steps)),
                      symmetric_scheme_parameters(start, steps), method="Nelder-Mead",
                      options={"maxfev": evaluations, "xatol": 1e-5, "fatol": 1e-9})
    return symmetric_scheme_weights(result.x, key_count, steps)


def truth_rms(frames, case):
    """RMS over frames and vertices of the distance to the case's true frames, over the diagonal."""
    diagonal = sm.bounding_box_diagonal(case.keyframes.reshape(-1, 3))
    rms = ground_truth_distance(frames, case.truth, diagonal)[2]
    return float(np.sqrt(np.mean(rms**2)))


def bound(case, search_evaluations=0):
    """{scheme: (vertex-space RMS, feature-space RMS)} for a closed captured case; with
    search_evaluations > 0 also "searched_4keys"."""
    keys = case.keyframes[case.path]
    manifold = sm.ShapeManifold(topology_of(case), keys)

    def reconstructed_rms(weights):
        return truth_rms(manifold.sample_weights(weights)[0], case)

    all_weights = {scheme: scheme_weights(scheme, len(keys), case.frames_per_segment) for scheme in SCHEMES}
    for scheme, offsets in FITTED_OFFSETS.items():
        all_weights[scheme] = fitted_scheme_weights(keys, case.truth, offsets)
    if search_evaluations > 0:
        all_weights["searched_4keys"] = searched_scheme_weights(reconstructed_rms, all_weights["fitted_4keys"], len(keys),
                                                                case.frames_per_segment, search_evaluations)
    return {scheme: (truth_rms(np.einsum("fk,kvx->fvx", weights, keys), case), reconstructed_rms(weights))
            for scheme, weights in all_weights.items()}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--datasets", type=pathlib.Path, default=DATASETS, help=f"pose sets (default {DATASETS})")
    parser.add_argument("--search", type=int, default=0, metavar="N",
                        help="also search the 4-key scheme through our reconstruction, N evaluations a case (default 0: off)")
    args = parser.parse_args(argv)
    gallops = evidence_cases.gallop_cases(args.datasets)
    if not gallops:
        raise SystemExit(f"no {evidence_cases.GALLOP_FOLDER} folder in {args.datasets}")
    print("case            scheme            vertex space (x CR)   lengths and angles (x CR)")
    for case in gallops:
        results = bound(case, args.search)
        reference = results["catmull_rom"][0]
        for scheme, (vertex, features) in results.items():
            print(f"{case.name:15s} {scheme:17s} {vertex:.4f} ({vertex / reference:.2f})         "
                  f"{features:.4f} ({features / reference:.2f})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
