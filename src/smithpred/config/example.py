"""The commented example arm file written by ``smithpred init`` (the thesis arm, chapter 3)."""

from __future__ import annotations

__all__ = ["EXAMPLE_TOML"]

EXAMPLE_TOML = """\
# smithpred arm file: describe your arm, pick a design, then run
#   smithpred design   arm.toml [--json]
#   smithpred simulate arm.toml --out results/
#   smithpred analyze  arm.toml --out results/ [--json]
# This example is the thesis arm (Tasdelen 2013, (3.1)-(3.2)) with the design of section 2.3.3.
# Units: seconds, rad/s. Indices in error messages count from 1 (plant.modes[1] is mode 1).

# ---------------------------------------------------------------------------------------------
# The plant model (thesis (2.2)), torque -> angular velocity:
#   P(s) = K/s * exp(-Td s) * R0(s)
#   R0(s) = w0^2/(s^2 + 2 z0 w0 s + w0^2) * prod_k (s^2/wt_k^2 + 2 zt_k s/wt_k + 1)
#                                                 / (s^2/w_k^2  + 2 z_k s/w_k   + 1)
# Every damping ratio in (0, 1); 0 < omega0 < omega_tilde_k < omega_k is expected (thesis 2.2),
# a file that breaks it is still used, with a warning.
[plant]
K = 20.0          # velocity gain, > 0 (required)
Td = 0.2          # dead time [s], >= 0 (required)
omega0 = 95.0     # rigid-mode natural frequency [rad/s], > 0 (required)
zeta0 = 0.15      # rigid-mode damping ratio, in (0, 1) (required)

# Flexible modes: one [[plant.modes]] block per anti-resonance/resonance pair (any number,
# including none).
[[plant.modes]]
omega_tilde = 115.0   # anti-resonance frequency [rad/s], > omega0
zeta_tilde = 0.22     # anti-resonance damping, in (0, 1)
omega = 125.0         # resonance frequency [rad/s], > omega_tilde
zeta = 0.06           # resonance damping, in (0, 1)

# The true plant used by `simulate` and `analyze` (margins, responses). Optional: every key of
# [plant] may be given (K, Td, omega0, zeta0, modes); the missing ones are the model's values.
# A `modes` list here replaces the model's list as a whole.
[plant.true]
K = 20.0
Td = 0.2

# Parameter uncertainty for the robustness families of [analysis.robustness]: the true value
# of each parameter lies in nominal * (1 - rel, 1 + rel), rel in [0, 1).
# `relative` applies to every parameter; a parameter name overrides it. Names: K, Td, omega0,
# zeta0 and, for mode k, omega_tildek, zeta_tildek, omegak, zetak (omega_tilde1, zeta1, ...).
[plant.uncertainty]
relative = 0.2        # thesis section 3.3: +-20% on all 8 parameters
# Td = 0.3            # e.g. a less certain dead time

# ---------------------------------------------------------------------------------------------
# The internal-model design of C0 (thesis (2.8)): closed-loop poles at -a (double) and at the
# roots of the free denominator of Q. `kind` is one of
#   "constant"                2.3.1  rejects constant loads         parameters: a
#   "constant_ramp"           2.3.2  + ramps                        parameters: a, e  (pole -e)
#   "constant_sinusoid"       2.3.3  + a sinusoid at omega_d        parameters: a, e, f, omega_d
#                                    (poles: roots of s^2 + e s + f)
#   "constant_ramp_sinusoid"  2.3.4  constant + ramp + sinusoid     parameters: a, e, f, n,
#                                    omega_d (poles: roots of (s^2 + e s + f)(s + n))
#   "general"   any disturbance model:
#       a = 1.0
#       system_type = 1          # poles of Cv at s = 0 (1: constants, 2: + ramps), >= 0
#       sinusoids = [{omega = 1.5, multiplicity = 1}]   # rad/s, multiplicity >= 1
#       free_poles = [-2.0, {re = -1.0, im = 1.0}]      # real poles (< 0), complex pairs as
#                                                       # {re, im} or [re, im] (re < 0)
#     with exactly system_type + 2 * sum(multiplicity) - 1 free poles (a pair counts twice).
# Every parameter must be > 0.
[design]
kind = "constant_sinusoid"
a = 1.0
e = 2.0
f = 3.0
omega_d = 1.5     # the load frequency to reject [rad/s]

# ---------------------------------------------------------------------------------------------
# The Smith predictor (thesis (2.3)):
#   Cv(s) = R0_hat^-1(s)/(1 + eps s)^2 / K_hat * C0(s) / (1 + C0(s) (1 - exp(-Td_hat s))/s)
[controller]
K_hat = 20.0        # gain estimate, > 0 (default: plant.K)
Td_hat = 0.2        # dead-time estimate [s], >= 0 (default: plant.Td)
eps = 1e-3          # roll-off of the approximate inverse, > 0, well below 1/omega_max (default)
R0_hat = "plant"    # the flexible modes the controller inverts: "plant" (the [plant] model,
                    # default), "none" (no inverse), or a table
                    # [controller.R0_hat] with omega0, zeta0 and [[controller.R0_hat.modes]]
pade_order = 2      # order of the Pade approximation of exp(-Td_hat s) in the rational
                    # implementation (thesis 2.4, Table 2.1), 1..10 (default 2)

# The reference filter (thesis 2.5) H(s) = 1/(1 + s/omega_h), on the reference path only.
[filter]
omega_h = 0.48      # rad/s (> 0); "auto": cancel the fastest negative real zero of T0;
                    # "none": H = 1 (default when [filter] is absent). 0.48 is the thesis's
                    # value (3.1); T0's real zero is in fact -0.413, which "auto" cancels.

# ---------------------------------------------------------------------------------------------
# Time responses (`smithpred simulate`), with the true plant: each run writes <name>.csv
# (columns t, r, d, y, u) and <name>.png. y is the velocity, u the torque, d a load (torque)
# disturbance at the plant input: y = P (u + d).
[simulation]
horizon = 20.0      # [s], > 0 (default 20)
dt = 0.01           # output sample spacing [s], > 0 (default 0.01)

# A run has a name (letters, digits, _ and -) and a `reference` and/or a `load` signal:
#   {kind = "step", amplitude = A, start = t0}        A for t >= t0
#   {kind = "ramp", amplitude = A, start = t0}        A (t - t0) for t >= t0
#   {kind = "sinusoid", amplitude = A, omega = w, start = t0}   A sin(w (t - t0)) for t >= t0
# amplitude defaults to 1, start to 0.
[[simulation.runs]]
name = "reference_step"
reference = {kind = "step", amplitude = 1.0}

[[simulation.runs]]
name = "load_step"
load = {kind = "step", amplitude = 1.0, start = 1.0}

[[simulation.runs]]
name = "load_sinusoid"
load = {kind = "sinusoid", amplitude = 1.0, omega = 1.5}

# ---------------------------------------------------------------------------------------------
# Margins, vector-margin map and robustness (`smithpred analyze`).
[analysis]
# frequencies: the grid of the Nyquist and robust-stability plots [rad/s], {min, max, points}
# (log-spaced) or an increasing array
frequencies = {min = 0.01, max = 1000.0, points = 600}

# Vector margin over true (K, Td) with the controller fixed (thesis Fig. 3.7): the true plant's
# modes are kept, its gain and delay swept. Grids are {min, max, points} (linear) or increasing
# arrays. Omit the table to skip the map.
[analysis.vm_map]
K = {min = 1.0, max = 60.0, points = 30}
Td = {min = 0.0, max = 0.55, points = 23}

# Robust stability (thesis (3.5)-(3.6)) over plant families built from [plant.uncertainty]:
# "one_at_a_time" (each parameter at its two extremes), "corners" (all 2^p combinations),
# "monte_carlo" (n uniform samples, reproducible with seed). Omit the table to skip.
[analysis.robustness]
families = ["one_at_a_time", "corners"]
n = 200             # monte_carlo samples, 1..100000 (default 200)
seed = 2013         # monte_carlo seed, >= 0 (default 0)
"""
