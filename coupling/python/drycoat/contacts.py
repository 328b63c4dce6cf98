"""Contact models of the particle scenes: the thesis' Walton-Braun partially latching
spring (ch. 3, table 3.1) and a linear spring-dashpot alternative, as data, their mapping
to LIGGGHTS 3.8.0 input lines, their analytic impact (contact time, maximum overlap,
restitution), the thesis' time step (eq. 3.1) and a time-step guard. No LIGGGHTS run here;
tests/python/test_contacts.py checks all of it against scripted impacts
(tests/liggghts/in.impact). PHYSICS.md section 4.

Types: particle types 1..n (one per (d, rho) given), the walls one more type n+1, so that
particle-particle and particle-wall friction are separate type pairs (mu, mu_wall).

Walton-Braun (thesis: loading k1 = kn, unloading k2 = k1/e^2, e = sqrt(k1/k2), no viscous
damping). Normal force of an overlap delta with maximum delta_max so far:
    loading (delta = delta_max):  F = k1 delta
    un-/reloading:                F = k2 (delta - delta_0),  delta_0 = delta_max (1 - k1/k2)
    below delta_0: F = 0 (no tension), and delta_max is lowered so that the unloading line
    passes through the current overlap (a reload climbs at k2 from there)
A head-on impact at speed v (reduced mass m*): delta_max = v sqrt(m*/k1); loading lasts
(pi/2) sqrt(m*/k1), unloading e times that, t_c = (pi/2) sqrt(m*/k1) (1 + e); it leaves
at e v. The force ends at delta_0 > 0: the surfaces still overlap, force-free, for another
delta_0 / (e v) = (1 - e^2)/e sqrt(m*/k1).

LIGGGHTS mapping: `gran model edinburgh/stiffness` with `fixKc on` and overlapExponent 1
is this force law exactly (src/normal_model_edinburgh_stiffness.h, fixKc branch):
    LoadingStiffness               = k1 (N/m, per type pair)          -> kn
    UnloadingStiffness             = k2/k1 = 1/e^2 (per type pair)    -> kn2k1, k2 = kn kn2k1
    overlapExponent                = 1 (linear: delta^dex)
    coefficientAdhesionStiffness   = 0 (kn2kc: no adhesion branch)
    adhesionExponent               = 1 (multiplies kc = 0), pullOffForce 0, surfaceEnergy 0
    coefficientRestitution         = 1: gamma_n = sqrt(4 m* kn / (1 + (pi/ln e)^2)) and
        ln 1 = +0, pi/0 = +inf, 4 m* kn / inf = 0: no viscous damping, no NaN (IEEE; the
        property check accepts 0.05 < e <= 1). e = 0.85 lives in UnloadingStiffness.
    limitForce on (the default): a negative force (below delta_0) is cut to 0.
    tangential history: kt = kn = k1, Coulomb limit mu |F_n| (coefficientFriction).
With limitForce on, k_adh = 0 and e = 1 nothing else of the Edinburgh model acts.

`hooke/hysteresis`, the model the issue named, cannot do this. Its unloading stiffness is
Luding's (src/normal_model_hooke_hysteresis.h; fix names coefficientMaxElasticStiffness =
kn2kcMax = K, coefficientAdhesionStiffness = kn2kc, coefficientPlasticityDepth = phiF):
k2 = k1 + (K k1 - k1) delta_max/delta*, delta* = K/(K - 1) phiF 2 R*, rising with the
overlap reached; beyond delta* the contact is elastic with K k1 about delta* (the loading
itself follows K k1 there). Its restitution therefore depends on the impact speed: with
s = v sqrt(m*/k1)/delta*, e^2 = 1/(1 + (K - 1) s) for s <= 1, e^2 = 1 - (1 - 1/K)/s^2 beyond
(`hysteresis_restitution`): 1/sqrt(K) at one speed only, towards 1 on both sides. The
issue's "phiF small enough that k2 reaches k2Max at a negligible overlap" makes the contact
elastic at K k1 (measured e = 0.9996-1.0000); a constant k2 is not reachable with any phiF.
`hysteresis_lines` writes the issue's mapping (kn from per-type Young's moduli at a
characteristic velocity) so that the test can show this; it is not a `contact_model`.

Linear spring-dashpot alternative (`hooke/stiffness`, absolute damping, as dem/sector.py):
    F = kn delta + eta d(delta)/dt,  eta = 2 sqrt(kn m* / (1 + (pi/ln e)^2))
so that e = exp(-pi zeta/sqrt(1 - zeta^2)), zeta = eta/(2 sqrt(kn m*)), at every speed;
t_c = pi/sqrt(kn/m* - (eta/2m*)^2) (to delta = 0; the dashpot pulls in its last part);
delta_max = (v/w0) exp(-zeta/sqrt(1 - zeta^2) atan(sqrt(1 - zeta^2)/zeta)), w0 = sqrt(kn/m*).
Properties kn, kt = kn, gamman_abs = eta (per pair: it depends on m*), gammat_abs = 0.

m* = m_i m_j/(m_i + m_j) for two particles, m for a particle and a wall.

kn = 2000 N/m is soft for the tip speed: delta_max = v sqrt(m*/k1) at 50 m/s is 0.25 d
(75 um, 2500 kg/m3, pair), 0.35 d (same, wall), 0.81 d (400 um, 5000 kg/m3, pair) and
1.14 d (same, wall): beyond d/2 the centre crosses a wall and the particle tunnels (primitive
and mesh walls alike, tests/python/test_contacts.py).
"""
import math
import re
from collections import namedtuple

from drycoat.params import Param, ParamError, ParamSet

MODELS = ("walton-braun", "spring-dashpot")

PARAMS = ParamSet("contacts", [
    Param("contact_model", "walton-braun", "-", "normal contact law (thesis: walton-braun)", choices=MODELS),
    Param("kn", 2000.0, "N/m", "normal stiffness of every pair (walton-braun: the loading stiffness k1)",
          (1e-3, 1e9)),
    Param("restitution", 0.85, "-", "coefficient of restitution of every pair", (0.05, 1.0)),
    Param("mu", 0.4, "-", "particle-particle friction coefficient", (0.0, 10.0)),
    Param("mu_wall", 0.8, "-", "particle-wall friction coefficient", (0.0, 10.0)),
    Param("steps_per_collision", 40, "-", "n of thesis eq. 3.1: dt = pi e sqrt(m/(2 kn)) / n", (10, 10000)),
])
DEFAULTS = PARAMS.defaults()

# The guard's floor: the stiffest spring of any pair gets at least this many steps per
# half period (walton-braun: pi sqrt(m*/k2), the unloading spring; spring-dashpot: t_c).
MIN_STEPS = 10

# The wall type's entries of a hooke/hysteresis mapping (not used by the two models).
POISSON = 0.3

# One pair of types in contact: name "i-j" or "i-wall"; m_star reduced mass (kg); r_star
# reduced radius (m); kn, e, mu; wall: particle-wall.
Pair = namedtuple("Pair", "name model m_star r_star kn e mu wall")


def sphere_mass(d, rho):
    return rho * math.pi * d ** 3 / 6


def parse_params(pairs):
    return PARAMS.parse(pairs)


def contact_pairs(p, particles):
    """Every type pair of a scene: particles = [(d, rho), ...] (types 1..n), the walls
    type n+1. Returns [Pair], particle pairs i <= j first, then each particle-wall."""
    out = []
    ms = [sphere_mass(d, rho) for d, rho in particles]
    rs = [d / 2 for d, _ in particles]
    n = len(particles)
    for i in range(n):
        for j in range(i, n):
            out.append(Pair(f"{i + 1}-{j + 1}", p["contact_model"], ms[i] * ms[j] / (ms[i] + ms[j]),
                            rs[i] * rs[j] / (rs[i] + rs[j]), p["kn"], p["restitution"], p["mu"], False))
    for i in range(n):
        out.append(Pair(f"{i + 1}-wall", p["contact_model"], ms[i], rs[i], p["kn"], p["restitution"],
                        p["mu_wall"], True))
    return out


def wall_pair(p, particle):
    """The particle-wall pair of a scene of one particle set, particle = (d, rho)."""
    return [q for q in contact_pairs(p, [particle]) if q.wall][0]


# ---------------------------------------------------------------- analytic impacts

def damping(kn, m_star, e):
    """Spring-dashpot absolute damping eta (N s/m) giving restitution e."""
    if e >= 1.0:
        return 0.0
    a = math.pi / math.log(e)
    return 2 * math.sqrt(kn * m_star / (1 + a * a))


def _zeta(pair):
    return damping(pair.kn, pair.m_star, pair.e) / (2 * math.sqrt(pair.kn * pair.m_star))


def dashpot_contact_time(kn, eta, m_star):
    """Duration of a linear spring-dashpot contact given its absolute damping eta (N s/m):
    pi / sqrt(kn/m* - (eta/2m*)^2) (the sector's table 7.1 gives kn and eta, thesis ch. 7)."""
    w2 = kn / m_star - (eta / (2 * m_star)) ** 2
    if w2 <= 0:
        raise ParamError("overdamped contact (eta too large for kn): no rebound; lower damping_scale")
    return math.pi / math.sqrt(w2)


def dashpot_restitution(kn, eta, m_star):
    """Coefficient of restitution of the linear spring-dashpot given eta: exp(-pi z / sqrt(1 - z^2)),
    z = eta / (2 sqrt(kn m*))."""
    z = eta / (2 * math.sqrt(kn * m_star))
    return math.exp(-math.pi * z / math.sqrt(1 - z * z))


def contact_time(pair):
    """Duration of the contact force of a head-on impact (independent of the speed):
    walton-braun (pi/2) sqrt(m*/k1) (1 + e); spring-dashpot pi/w_d (touch to delta = 0)."""
    if pair.model == "walton-braun":
        return 0.5 * math.pi * math.sqrt(pair.m_star / pair.kn) * (1 + pair.e)
    z = _zeta(pair)
    return math.pi * math.sqrt(pair.m_star / pair.kn) / math.sqrt(1 - z * z)


def overlap_time(pair):
    """Duration of the overlap (touch to delta = 0): walton-braun's force ends at
    delta_0 = (1 - e^2) delta_max, which the surfaces cross force-free at e v."""
    if pair.model == "walton-braun":
        return contact_time(pair) + (1 - pair.e ** 2) / pair.e * math.sqrt(pair.m_star / pair.kn)
    return contact_time(pair)


def max_overlap(pair, v):
    """Largest overlap of a head-on impact at approach speed v (m)."""
    w0 = math.sqrt(pair.kn / pair.m_star)
    if pair.model == "walton-braun":
        return v / w0
    z = _zeta(pair)
    if z == 0.0:
        return v / w0
    s = math.sqrt(1 - z * z)
    return v / w0 * math.exp(-z / s * math.atan(s / z))


def check_wall_impact(c, wall, v, d, impact, wall_name, note=""):
    """Refuse contacts too soft for a head-on wall impact at speed v: an overlap beyond d/2
    puts the centre past the wall and the particle tunnels (module docstring). impact and
    wall_name word the message; for Walton-Braun it names the kn that keeps the overlap at
    d/2 (delta_max = v sqrt(m*/kn)). Returns the overlap / d."""
    ratio = max_overlap(wall, v) / d
    if ratio > 0.5:
        kn_min = wall.m_star * (v / (0.5 * d)) ** 2 if c["contact_model"] == "walton-braun" else None
        raise ParamError(f"kn={c['kn']:g}: a {d * 1e6:.0f} um particle {impact} would overlap it by {ratio:.2f} d, "
                         f"beyond d/2, and pass through the {wall_name}"
                         + (f"; kn >= {math.ceil(kn_min):.0f} N/m keeps it below d/2" if kn_min else "") + note)
    return ratio


def tunnelling_speed(wall, d):
    """The approach speed at which a head-on wall impact overlaps d/2 (m/s): beyond it the
    centre passes the wall plane and the particle can go through. Both models' largest
    overlap is proportional to v / sqrt(kn) at a given e (max_overlap)."""
    return 0.5 * d / max_overlap(wall, 1.0)


def kn_for_speed(c, wall, v, d):
    """The kn (N/m) at which a head-on wall impact at v overlaps d/2 (the overlap goes as
    v / sqrt(kn), the damping ratio depends on e only)."""
    return c["kn"] * (v / tunnelling_speed(wall, d)) ** 2


def rebound_impact(c, wall, v_tip, d, factor=None):
    """The hardest wall impact a blade can cause: a particle at rest in the lab struck
    head-on by a blade tip at v_tip leaves it at up to (1 + e) v_tip (factor None) and may
    meet the casing at that speed, head-on. Measured (chamber-dem, light, 8000 rpm, kn 2000
    N/m): a particle shuttling between the tips and the casing reached 72 m/s radially,
    above the casing's 62.8 m/s, and left through the casing at 1.1 ms. One moving towards
    the blade leaves faster, and particles struck again outrun any single strike: factor
    gives the fastest speed as a measured multiple of v_tip instead (original-size:
    `speed_bound`). Returns (speed, overlap / d, the kn that keeps that overlap at d/2) --
    not a refusal: the check above refuses the direct impacts; this worst case is warned
    about and recorded, the run watches the fastest particle (fix speed/max), and a
    particle that does tunnel stops the run (LIGGGHTS' lost-atoms check, worded by
    lost_particle_message)."""
    v = (factor if factor else 1 + c["restitution"]) * v_tip
    return v, max_overlap(wall, v) / d, kn_for_speed(c, wall, v, d)


def rebound_warning(c, v, ratio, kn_min, what="(1 + e) x tip speed"):
    """One line for a worst-case rebound impact beyond d/2, '' otherwise."""
    if ratio <= 0.5:
        return ""
    return (f"warning: a particle thrown off a blade tip at {what} = {v:.1f} m/s would overlap the "
            f"casing by {ratio:.2f} d at kn={c['kn']:g} and can pass through it (the run then stops, lost atoms)"
            + (f"; kn >= {kn_min:.0f} N/m keeps it below d/2" if kn_min else ""))


def speed_watch_line(wall, d, omega=0.0, rmax=None, fix_id="fast"):
    """fix speed/max (coupling/liggghts/fix_speed_max.md) watching the fastest particle and
    counting the particle-steps faster than the tunnelling speed; omega (rad/s about +z):
    the scene has walls turning at it, within rmax (m) of the axis, and the speed watched is
    the larger of |v| and, there, the speed relative to them, |v - omega z x r|."""
    return (f"fix             {fix_id} all speed/max limit {tunnelling_speed(wall, d):.9g}"
            + (f" omega {omega:.12g}" if omega else "") + (f" rmax {rmax:.9g}" if omega and rmax else ""))


def fastest_particle(log_text, c=None, wall=None, d=None, v_tip=None):
    """fix speed/max's summary (the last in the log) as a dict: speed_m_per_s (relative to
    the walls, fixed or turning, when the fix was given omega), id, step,
    above_tunnelling (particle-steps faster than the tunnelling speed), first_above_step;
    with the contact, wall pair and d: the tunnelling speed, the overlap a head-on wall
    impact at the fastest speed reaches and the kn that keeps it at d/2; with v_tip: the
    fastest speed over it. None without a summary (a run that stopped on an error)."""
    num = r"(-?[0-9.]+(?:e[+-]?[0-9]+)?)"
    m = re.findall(rf"fix speed/max \S+: fastest particle {num} at {num} m/s, step {num}"
                   r"(?: \(relative to walls at rest or turning at \S+ rad/s(?: within \S+ m of the axis)?\))?"
                   rf"(?:; {num} particle-steps faster than {num} m/s \(the first at step {num}\))?", log_text)
    if not m:
        return None
    pid, v, step, above, limit, first = m[-1]
    out = {"speed_m_per_s": float(v), "id": int(float(pid)), "step": int(float(step))}
    if above:
        out.update(above_tunnelling=int(float(above)), tunnelling_speed_m_per_s=float(limit),
                   first_above_step=int(float(first)))
    if wall is not None:
        out.update(head_on_overlap_d=max_overlap(wall, float(v)) / d, kn_for_d_half=kn_for_speed(c, wall, float(v), d))
    if v_tip:
        out["over_tip_speed"] = float(v) / v_tip
    return out


def fastest_warning(fast):
    """One line when particles moved faster than the tunnelling speed, '' otherwise."""
    if not fast or not fast.get("above_tunnelling"):
        return ""
    return (f"warning: particles moved faster than {fast['tunnelling_speed_m_per_s']:.1f} m/s (a head-on wall impact "
            f"there overlaps d/2) for {fast['above_tunnelling']} particle-steps, the first at step "
            f"{fast['first_above_step']}; the fastest, particle {fast['id']}, at {fast['speed_m_per_s']:.1f} m/s"
            + (f" ({fast['over_tip_speed']:.2f} x tip speed)" if "over_tip_speed" in fast else "")
            + (f"; kn >= {fast['kn_for_d_half']:.3g} N/m keeps a head-on impact at that speed below d/2"
               if "kn_for_d_half" in fast else ""))


def lost_particle_message(log_text, kn_min=None, kn_now=None):
    """'' or the explanation of LIGGGHTS' 'Lost atoms' error in a chamber scene. When the
    contact already meets the worst-rebound bound (kn_now >= kn_min) the particle passed
    through elsewhere: said so, not a lower kn suggested. Measured: original-size at 10000
    rpm with kn 2e5 N/m (bound 177 356) lost one at ~0.016 s; a rerun without the restart
    file (whose re-neighbouring changes the chaotic path) did not lose it by 0.019 s."""
    if "Lost atoms" not in log_text:
        return ""
    if kn_min and kn_now and kn_now >= kn_min:
        return ("a particle left the chamber (it passed through a wall although kn=" + f"{kn_now:g}"
                + f" N/m meets the worst single rebound impact's bound {kn_min:.0f} N/m: repeated impacts, or an "
                "edge or corner of the wall mesh); raise kn further or lower the rpm, and report it")
    return ("a particle left the chamber (it passed through a wall: the contact is too soft for the impact "
            "speed, thesis eq. 3.1's kn is soft at tip speed)"
            + (f"; kn >= {kn_min:.0f} N/m keeps the worst rebound impact below d/2" if kn_min else "")
            + ", or lower the rpm")


def restitution(pair):
    """Separation over approach speed: e for either model, at every speed."""
    if pair.model == "walton-braun":
        return math.sqrt(pair.kn / unloading_stiffness(pair))
    return dashpot_restitution(pair.kn, damping(pair.kn, pair.m_star, pair.e), pair.m_star)


def unloading_stiffness(pair):
    """Walton-Braun k2 = k1/e^2."""
    return pair.kn / pair.e ** 2


def stored_contact_energy(c, fn, delta):
    """F (delta - delta_0) of each contact, the term of the thesis' stored contact energy
    density E_p = (1/V) sum_ij F_ij (delta_ij - delta_ij0) (ch. 3.4; PHYSICS.md section 4),
    from a sample's normal force magnitude fn and overlap delta (arrays).
      walton-braun: delta_0 is where the unloading line F = k2 (delta - delta_0) meets zero;
        on it delta - delta_0 = F / k2, and on the loading line F = k1 delta the unloading
        from here would start at delta_0 = delta (1 - k1/k2): again delta - delta_0 = F / k2.
        So the term is F^2 / k2 on both branches, k2 = k1 / e^2;
      spring-dashpot: delta_0 = 0 and F the spring's k delta (the dashpot stores nothing):
        k delta^2.
    For a linear spring the elastic energy stored is half of this term (1/2 F^2 / k2,
    1/2 k delta^2): E_p as the thesis writes it is twice the recoverable elastic energy."""
    import numpy as np
    fn, delta = np.asarray(fn, dtype=float), np.asarray(delta, dtype=float)
    if c["contact_model"] == "walton-braun":
        return fn ** 2 / (c["kn"] / c["restitution"] ** 2)
    return c["kn"] * delta ** 2


def resolution_time(pair):
    """The time the step must resolve: half a period of the pair's stiffest spring,
    walton-braun pi sqrt(m*/k2) = 2e/(1+e) t_c (the unloading; 0.92 t_c at e = 0.85),
    spring-dashpot t_c."""
    if pair.model == "walton-braun":
        return math.pi * math.sqrt(pair.m_star / unloading_stiffness(pair))
    return contact_time(pair)


# ---------------------------------------------------------------- time step

def thesis_time_step(m, kn, e, n):
    """Thesis eq. 3.1 as printed: dt = pi e sqrt(m/(2 kn)) / n, m the particle mass (with
    several particle types, the lightest's), n the steps per collision. For two equal
    particles (m* = m/2) this is pi sqrt(m*/k2)/n, the half period of the unloading spring
    over n; a particle-wall pair (m* = m) is sqrt(2) longer. Walton-Braun at e = 0.85: a
    pair's contact t_c gets (1+e)/(2e) n = 1.09 n steps, a wall contact 1.54 n."""
    return math.pi * e * math.sqrt(m / (2 * kn)) / n


def check_time_step(dt, pairs, min_steps=MIN_STEPS):
    """Refuse a step too long for the stiffest contact: dt <= min over pairs of
    resolution_time / min_steps. Returns that limit."""
    worst = min(pairs, key=resolution_time)
    limit = resolution_time(worst) / min_steps
    if dt > limit * (1 + 1e-12):
        what = ("its unloading spring k2 = kn/e^2 rebounds in pi sqrt(m*/k2)" if worst.model == "walton-braun"
                else "it lasts t_c")
        raise ParamError(f"dt={dt:.3g}: too long for the stiffest contact, {worst.name} (m* = {worst.m_star:.3g} kg, "
                         f"kn = {worst.kn:.4g} N/m, e = {worst.e:.3g}): {what} = {resolution_time(worst):.3g} s; "
                         f"accepted dt <= {limit:.3g} s ({min_steps} steps)")
    return limit


# ---------------------------------------------------------------- LIGGGHTS input

def model_words(p):
    """(model, settings) words of `pair_style gran` and `fix wall/gran`: a pair style takes
    them together, a wall fix takes the settings after the wall's own arguments
    (`wall_fix`)."""
    if p["contact_model"] == "walton-braun":
        return ("model edinburgh/stiffness tangential history", "fixKc on limitForce on tangential_damping off")
    return ("model hooke/stiffness tangential history", "absolute_damping on tangential_damping off")


def pair_style(p):
    model, settings = model_words(p)
    return f"pair_style      gran {model} {settings}"


def wall_fix(p, fix_id, walls, group="all"):
    """The wall fix of a scene: walls = 'primitive type 2 xplane 0.0' or
    'mesh n_meshes 2 meshes rotor chamber' (mesh/surface fixes of the wall type)."""
    model, settings = model_words(p)
    return f"fix             {fix_id} {group} wall/gran {model} {walls} {settings}"


def analytic_wall_fix(p, fix_id, walls, wall_type=2, group="all"):
    """The exact walls of a scene in one drycoat fix wall/analytic (its .md): walls =
    'zcylinder R CX CY inside|outside [omega W] ...' / 'plane PX PY PZ NX NY NZ ...', of the
    wall type; the same law and the same property/global values as `wall_fix`."""
    model = "walton-braun" if p["contact_model"] == "walton-braun" else "hooke"
    return f"fix             {fix_id} {group} wall/analytic model {model} type {wall_type} {walls}"


def _matrix(nt, value):
    """A peratomtypepair matrix, row by row, from value(i, j) (types 1..nt)."""
    return " ".join(f"{value(i, j):.10g}" for i in range(1, nt + 1) for j in range(1, nt + 1))


def property_lines(p, particles):
    """`fix property/global` lines of a scene with particle types 1..n ([(d, rho), ...])
    and the walls type n+1. The wall-wall entries are never used (walls do not touch);
    they repeat the first particle-wall pair's."""
    nt = len(particles) + 1
    pairs = {}
    for pr in contact_pairs(p, particles):
        a, b = pr.name.split("-")
        i, j = int(a), (nt if b == "wall" else int(b))
        pairs[(i, j)] = pairs[(j, i)] = pr
    pairs[(nt, nt)] = pairs[(1, nt)]

    def matrix(fix_id, name, value):
        return f"fix {fix_id} all property/global {name} peratomtypepair {nt} " + _matrix(
            nt, lambda i, j: value(pairs[(i, j)]))

    mu = matrix("c_mu", "coefficientFriction", lambda q: q.mu)
    if p["contact_model"] == "walton-braun":
        return [
            matrix("c_k1", "LoadingStiffness", lambda q: q.kn),
            matrix("c_k2", "UnloadingStiffness", lambda q: unloading_stiffness(q) / q.kn),
            matrix("c_kc", "coefficientAdhesionStiffness", lambda q: 0),
            matrix("c_e", "coefficientRestitution", lambda q: 1),      # no viscous damping
            matrix("c_f0", "pullOffForce", lambda q: 0),
            matrix("c_gs", "surfaceEnergy", lambda q: 0),
            "fix c_dex all property/global overlapExponent scalar 1",
            "fix c_cex all property/global adhesionExponent scalar 1",
            mu,
        ]
    return [
        matrix("c_kn", "kn", lambda q: q.kn),
        matrix("c_kt", "kt", lambda q: q.kn),
        matrix("c_gn", "gamman_abs", lambda q: damping(q.kn, q.m_star, q.e)),
        matrix("c_gt", "gammat_abs", lambda q: 0),
        mu,
    ]


def input_lines(p, particles):
    """Properties, pair style and pair coefficients: the particle part of a scene's
    contacts (the walls: `wall_fix`)."""
    return property_lines(p, particles) + [pair_style(p), "pair_coeff      * *"]


# ---------------------------------------------------------------- hooke/hysteresis (not used)

def hysteresis_youngs(pair_pp, pair_pw, char_vel, poisson=POISSON):
    """Per-type Young's moduli (particle, wall) for which hooke/hysteresis' loading
    stiffness kn = 16/15 sqrt(R*) Y* (15 m* V^2/(16 sqrt(R*) Y*))^(1/5) equals each pair's
    kn at characteristic velocity V. LIGGGHTS combines 1/Y* = (1-nu_i^2)/Y_i + (1-nu_j^2)/Y_j,
    so one particle type and the wall type fit their two pairs exactly (more particle types
    cannot: n+1 moduli for 2n + n(n-1)/2 pairs)."""
    def ystar(pr):
        return (15 / 16) * pr.kn ** 1.25 / math.sqrt(pr.r_star) / (pr.m_star * char_vel ** 2) ** 0.25
    ypp, ypw = ystar(pair_pp), ystar(pair_pw)
    y_p = 2 * (1 - poisson ** 2) * ypp
    inv_w = 1 / ypw - (1 - poisson ** 2) / y_p
    if inv_w <= 0:
        raise ParamError("hooke/hysteresis: no wall Young's modulus gives the particle-wall kn")
    return y_p, (1 - poisson ** 2) / inv_w


def hysteresis_lines(p, particle, char_vel, phi_f, poisson=POISSON):
    """The hooke/hysteresis mapping the issue asked for, one particle type (d, rho) and the
    wall type 2: Young's moduli for kn, coefficientMaxElasticStiffness (kn2kcMax) = 1/e^2,
    coefficientAdhesionStiffness (kn2kc) = 0, coefficientPlasticityDepth (phiF) = phi_f,
    coefficientRestitution 1 (no damping). Returns (lines, (model, settings) words)."""
    pp, pw = contact_pairs({**p, "contact_model": "walton-braun"}, [particle])
    y_p, y_w = hysteresis_youngs(pp, pw, char_vel, poisson)
    lines = [
        f"fix h_y all property/global youngsModulus peratomtype {y_p:.10g} {y_w:.10g}",
        f"fix h_nu all property/global poissonsRatio peratomtype {poisson} {poisson}",
        f"fix h_v all property/global characteristicVelocity scalar {char_vel:.10g}",
        "fix h_e all property/global coefficientRestitution peratomtypepair 2 1 1 1 1",
        "fix h_k2 all property/global coefficientMaxElasticStiffness peratomtypepair 2 " + " ".join(
            [f"{1 / p['restitution'] ** 2:.10g}"] * 4),
        "fix h_kc all property/global coefficientAdhesionStiffness peratomtypepair 2 0 0 0 0",
        "fix h_phi all property/global coefficientPlasticityDepth peratomtypepair 2 " + " ".join(
            [f"{phi_f:.10g}"] * 4),
        f"fix h_mu all property/global coefficientFriction peratomtypepair 2 {p['mu']} {p['mu_wall']} "
        f"{p['mu_wall']} {p['mu_wall']}",
    ]
    return lines, ("model hooke/hysteresis tangential history", "tangential_damping off")


def hysteresis_restitution(pair, v, k2_ratio, phi_f):
    """Restitution of hooke/hysteresis (Luding's k2(delta_max)) at approach speed v:
    delta* = K/(K-1) phiF 2 R*, s = delta_max/delta*, delta_max = v sqrt(m*/k1) while s <= 1;
    e^2 = 1/(1 + (K-1) s) for s <= 1, else (loading at k2Max beyond delta*, the loop closes
    at delta*) e^2 = 1 - (1 - 1/K) k1 delta*^2/(m* v^2)."""
    K = k2_ratio
    dstar = K / (K - 1) * phi_f * 2 * pair.r_star
    d1 = v * math.sqrt(pair.m_star / pair.kn)
    if d1 <= dstar:
        return 1 / math.sqrt(1 + (K - 1) * d1 / dstar)
    return math.sqrt(1 - (1 - 1 / K) * (dstar / d1) ** 2)
