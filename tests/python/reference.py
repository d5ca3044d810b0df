"""The Zener quarter car written again from the equations, with numpy and scipy only: the independent
reference the FMU is checked against. Nothing here calls the project's code.

State x = [x1, x1', x2, xb, xb'] (hub, hub velocity, node, body, body velocity), input u = [y, y'].
    node:  k_s (x1 - x2) + c_s (x1' - x2') = k_tm (x2 - xb) + c_tm (x2' - xb')   (massless)
    hub:   m_u x1'' = k_t (y - x1) + c_t (y' - x1') - k_s (x1 - x2) - c_s (x1' - x2')
    body:  m_s xb'' = k_tm (x2 - xb) + c_tm (x2' - xb')                         (xb = 0 if fixed)
"""
import numpy as np
from scipy.linalg import expm
from scipy.optimize import minimize_scalar

TABLE_1 = dict(m_u=37.0, m_s=300.0, k_s=30e3, c_s=3000.0, k_t=425e3, c_t=0.0, k_tm=400e3, c_tm=0.0)


def matrices(p, body_fixed):
    """A (5x5) and B (5x2) of x' = A x + B u."""
    m_u, m_s, k_s, c_s = p["m_u"], p["m_s"], p["k_s"], p["c_s"]
    k_t, c_t, k_tm, c_tm = p["k_t"], p["c_t"], p["k_tm"], p["c_tm"]
    d = c_s + c_tm
    A = np.zeros((5, 5))
    B = np.zeros((5, 2))
    # x2' from the node balance.
    node = np.array([k_s, c_s, -(k_s + k_tm), 0.0 if body_fixed else k_tm, 0.0 if body_fixed else c_tm]) / d
    A[2] = node
    # Suspension force k_s (x1 - x2) + c_s (x1' - x2'), written out per state.
    f_s = np.array([k_s, c_s, -k_s, 0.0, 0.0]) - c_s * node
    A[0, 1] = 1.0
    A[1] = (np.array([-k_t, -c_t, 0.0, 0.0, 0.0]) - f_s) / m_u
    B[1] = np.array([k_t, c_t]) / m_u
    if not body_fixed:
        A[3, 4] = 1.0
        A[4] = f_s / m_s
    return A, B


def step_response(p, body_fixed, times, y0=0.01):
    """Exact response at `times` to the road stepping to y0 at t = 0, from rest."""
    A, B = matrices(p, body_fixed)
    M = np.zeros((7, 7))
    M[:5, :5] = A
    M[:5, 5:] = B
    z0 = np.array([0, 0, 0, 0, 0, y0, 0.0])
    return np.array([(expm(M * t) @ z0)[:5] for t in times])


def first_order_hold_response(p, body_fixed, times, road):
    """Exact states at `times` (uniform) for road.z linear between the samples `road` (road.v 0,
    which with c_t = 0 does not matter), from rest: one matrix exponential of the system with the
    road's value and slope as two more states."""
    A, B = matrices(p, body_fixed)
    h = times[1] - times[0]
    M = np.zeros((7, 7))
    M[:5, :5] = A
    M[:5, 5] = B[:, 0]
    M[5, 6] = 1.0
    step = expm(M * h)
    x = np.zeros(5)
    out = [x]
    for k in range(len(times) - 1):
        z = step @ np.concatenate([x, [road[k], (road[k + 1] - road[k]) / h]])
        x = z[:5]
        out.append(x)
    return np.array(out)


def hub_body_transfer(p, body_fixed, omega):
    """X1/Y and Xb/Y at omega (rad/s), from the two mass equations in the frequency domain."""
    jw = 1j * omega
    z_s = p["k_s"] + jw * p["c_s"]
    z_tm = p["k_tm"] + jw * p["c_tm"]
    z = z_s * z_tm / (z_s + z_tm)
    z_t = p["k_t"] + jw * p["c_t"]
    w2 = omega ** 2
    if body_fixed:
        hub = z_t / (z_t - w2 * p["m_u"] + z)
        return hub, 0.0 * hub
    body_over_hub = z / (z - w2 * p["m_s"])
    hub = z_t / (z_t - w2 * p["m_u"] + z - z * body_over_hub)
    return hub, hub * body_over_hub


def modes(p, body_fixed):
    """(hub (f_n Hz, zeta), body (f_n, zeta) or None) from the eigenvalues of A."""
    A, _ = matrices(p, body_fixed)
    n = 3 if body_fixed else 5
    lam = np.linalg.eigvals(A[:n, :n])
    pairs = sorted([l for l in lam if l.imag > 1e-9 * abs(l)], key=abs)
    mode = lambda l: (abs(l) / (2 * np.pi), -l.real / abs(l))
    hub = mode(pairs[-1])
    body = mode(pairs[0]) if not body_fixed else None
    return hub, body


def exact_optimum(p, body_fixed):
    """c_s maximizing the hub damping ratio: scipy's bounded Brent search on ln c_s."""
    zeta = lambda ln_c: -modes(dict(p, c_s=np.exp(ln_c)), body_fixed)[0][1]
    r = minimize_scalar(zeta, bounds=(np.log(100.0), np.log(1e5)), method="bounded",
                        options=dict(xatol=1e-10))
    return np.exp(r.x), -r.fun


def eq13_corrected(p):
    """Eq 13 with eq 11 derived again: c_s^2 w^2 at the optimum of eq 8 is k_sub^4 / (k_t + k_tm)^2."""
    k_t, k_s, k_tm, m_u = p["k_t"], p["k_s"], p["k_tm"], p["m_u"]
    poly = k_tm * k_s**2 + k_t * k_s**2 + k_tm**2 * k_s + 2 * k_t * k_tm * k_s + k_tm**2 * k_t
    k_sub4 = (k_tm + k_t) * (k_tm + k_s) * np.sqrt((k_tm + k_t) * poly)
    u = k_sub4 / (k_t + k_tm) ** 2
    K = k_tm + k_s
    k_eff = k_t + (k_tm * k_s * K + k_tm * u) / (K**2 + u)
    return np.sqrt(k_sub4) * np.sqrt(m_u) / ((k_tm + k_t) * np.sqrt(k_eff))


def cross_over(p):
    """(f Hz, |X1/Y|) where every body-fixed curve meets, found numerically: the frequency where
    |X1/Y| at c_s -> 0 equals |X1/Y| at c_s -> infinity, between the two resonances."""
    from scipy.optimize import brentq
    soft = lambda w: abs(hub_body_transfer(dict(p, c_s=1e-9, c_tm=0.0), True, w)[0])
    hard = lambda w: abs(hub_body_transfer(dict(p, c_s=1e12, c_tm=0.0), True, w)[0])
    K = p["k_s"] + p["k_tm"]
    w_soft = np.sqrt((p["k_t"] + p["k_s"] * p["k_tm"] / K) / p["m_u"])
    w_hard = np.sqrt((p["k_t"] + p["k_tm"]) / p["m_u"])
    w = brentq(lambda w: soft(w) - hard(w), w_soft * 1.0001, w_hard * 0.9999, xtol=1e-13)
    return w / (2 * np.pi), soft(w)


# The adjustable damper, from its definition: for 0 <= v <= v_comp_knee, F = c_comp_low v; above,
# c_comp_low v_comp_knee + c_comp_high (v - v_comp_knee); rebound (v < 0) mirrored.
MAP_COLUMNS = ["c_comp_low", "v_comp_knee", "c_comp_high", "c_reb_low", "v_reb_knee", "c_reb_high"]


def read_map(text):
    """{setting: dict of the six columns} from the CSV text (comments and blank lines skipped)."""
    lines = [l.strip() for l in text.splitlines() if l.strip() and not l.strip().startswith("#")]
    assert lines[0] == "setting," + ",".join(MAP_COLUMNS)
    rows = {}
    for line in lines[1:]:
        fields = line.split(",")
        rows[int(fields[0])] = dict(zip(MAP_COLUMNS, map(float, fields[1:])))
    return rows


def damper_force(c, v):
    if v >= 0:
        if v <= c["v_comp_knee"]:
            return c["c_comp_low"] * v
        return c["c_comp_low"] * c["v_comp_knee"] + c["c_comp_high"] * (v - c["v_comp_knee"])
    s = -v
    if s <= c["v_reb_knee"]:
        return -c["c_reb_low"] * s
    return -(c["c_reb_low"] * c["v_reb_knee"] + c["c_reb_high"] * (s - c["v_reb_knee"]))


def node_velocity(c, c_tm, rhs):
    """The v with F(v) + c_tm v = rhs: F is increasing and piecewise linear, so find the piece from the
    values at the knees and solve the line."""
    g = lambda v: damper_force(c, v) + c_tm * v
    knees = (-c["v_reb_knee"], 0.0, c["v_comp_knee"])
    if rhs < g(knees[0]):
        slope, v0 = c["c_reb_high"], knees[0]
    elif rhs < g(knees[1]):
        slope, v0 = c["c_reb_low"], knees[0]
    elif rhs <= g(knees[2]):
        slope, v0 = c["c_comp_low"], knees[1]
    else:
        slope, v0 = c["c_comp_high"], knees[2]
    return v0 + (rhs - g(v0)) / (slope + c_tm)


def nonlinear_rhs(p, body_fixed, c, road):
    """The right-hand side with the road height `road`: a number, or a function of time."""
    def f(t, x):
        y = road(t) if callable(road) else road
        x1, v1, x2, xb, vb = x
        # k_s (x1 - x2) + F(v) = k_tm (x2 - xb) + c_tm (x2' - xb'), with x2' = x1' - v.
        rhs = p["k_tm"] * (x2 - xb) - p["k_s"] * (x1 - x2) + p["c_tm"] * (v1 - vb)
        v = node_velocity(c, p["c_tm"], rhs)
        suspension = p["k_s"] * (x1 - x2) + damper_force(c, v)
        tyre = p["k_t"] * (y - x1) - p["c_t"] * v1
        d = [v1, (tyre - suspension) / p["m_u"], v1 - v, 0.0, 0.0]
        if not body_fixed:
            d[3], d[4] = vb, suspension / p["m_s"]
        return d
    return f


def nonlinear_response(p, body_fixed, c, road, h):
    """hub.z at the communication points of a run with the road held at road[k] over step k, by
    scipy's Radau at rtol 1e-11 from the equations, step by step."""
    from scipy.integrate import solve_ivp
    x = np.zeros(5)
    out = [0.0]
    for y in road:
        r = solve_ivp(nonlinear_rhs(p, body_fixed, c, y), (0.0, h), x, method="Radau", rtol=1e-11,
                      atol=1e-14)
        assert r.success, r.message
        x = r.y[:, -1]
        out.append(x[0])
    return np.array(out)


def nonlinear_interpolated_response(p, body_fixed, c, times, road, rtol=1e-10):
    """hub.z at `times` for road.z linear between the samples `road`, by scipy's Radau from the
    equations in one run (steps no longer than the sampling, so that it sees every kink)."""
    from scipy.integrate import solve_ivp
    h = times[1] - times[0]
    r = solve_ivp(nonlinear_rhs(p, body_fixed, c, lambda t: np.interp(t, times, road)),
                  (times[0], times[-1]), np.zeros(5), method="Radau", t_eval=times, max_step=h,
                  rtol=rtol, atol=1e-14)
    assert r.success, r.message
    return r.y[0]


def iso8608_road(klass, speed, duration, dt, seed):
    """Road height under the wheel (m) sampled every dt, for an ISO 8608 class (A to D) at `speed`
    (m/s): a sum of cosines with random phases whose displacement PSD is Gd(n0) (n/n0)^-2,
    n0 = 0.1 cycle/m, Gd(n0) the class's geometric mean (A 16e-6, B 64e-6, C 256e-6, D 1024e-6 m^3)."""
    gd0 = {"A": 16e-6, "B": 64e-6, "C": 256e-6, "D": 1024e-6}[klass]
    rng = np.random.default_rng(seed)
    n = np.geomspace(0.011, 2.83, 400)          # spatial frequencies, cycle/m
    dn = np.gradient(n)
    amplitude = np.sqrt(2 * gd0 * (n / 0.1) ** -2 * dn)
    phase = rng.uniform(0, 2 * np.pi, len(n))
    t = np.arange(round(duration / dt)) * dt
    return (amplitude * np.cos(2 * np.pi * np.outer(t * speed, n) + phase)).sum(axis=1)


# Tyre lift-off and travel stops. The tyre's total load is static_load + k_t (y - x1) + c_t (y' - x1');
# a tyre that can lift never pulls (the load stays >= 0). A stop acts in parallel with the spring on
# s = x1 - x2: k_bump (s - bump) beyond the bump clearance, k_rebound (s + rebound) beyond the rebound
# clearance. Positions from static equilibrium, so in the hub's equation the airborne tyre leaves
# -static_load (gravity and the static spring force).
NO_CONTACTS = dict(can_lift=False, static_load=337.0 * 9.81, bump=(np.inf, 0.0), rebound=(np.inf, 0.0))


def linear_curve(c):
    """The damper map curve of a linear shock absorber c."""
    return dict(c_comp_low=c, v_comp_knee=1.0, c_comp_high=c, c_reb_low=c, v_reb_knee=1.0, c_reb_high=c)


def stop_force(k, s):
    (bump, k_bump), (rebound, k_rebound) = k["bump"], k["rebound"]
    if s > bump:
        return k_bump * (s - bump)
    if s < -rebound:
        return k_rebound * (s + rebound)
    return 0.0


def contact_quantities(p, body_fixed, c, k, x, y):
    """(x', damper velocity, compression, tyre load before the lift-off limit) at state x, road y."""
    x1, v1, x2, xb, vb = x
    s = x1 - x2
    stop = stop_force(k, s)
    rhs = p["k_tm"] * (x2 - xb) - p["k_s"] * s - stop + p["c_tm"] * (v1 - vb)
    v = node_velocity(c, p["c_tm"], rhs)
    suspension = p["k_s"] * s + stop + damper_force(c, v)
    load = k["static_load"] + p["k_t"] * (y - x1) - p["c_t"] * v1
    tyre = (max(load, 0.0) if k["can_lift"] else load) - k["static_load"]
    d = [v1, (tyre - suspension) / p["m_u"], v1 - v, 0.0, 0.0]
    if not body_fixed:
        d[3], d[4] = vb, suspension / p["m_s"]
    return d, v, s, load


def contact_response(p, body_fixed, c, k, road, times, x0=None, rtol=1e-11):
    """States at `times` with the road held at road[i][1] from road[i][0] on (road[0][0] = times[0]),
    by scipy's Radau from the equations, stopping at every switch (the tyre's load crossing zero, a
    stop's clearance, the damper's zero and knees) and every road change, and starting again there:
    each piece is smooth. Returns the states and the list of switch times with their kind."""
    from scipy.integrate import solve_ivp
    x = np.zeros(5) if x0 is None else np.array(x0, dtype=float)
    out = np.full((len(times), 5), np.nan)
    switches = []
    breaks = [t for t, _ in road[1:]] + [times[-1]]
    t0 = times[0]
    for (start, y), end in zip(road, breaks):
        def f(t, x, y=y):
            return contact_quantities(p, body_fixed, c, k, x, y)[0]
        events = []
        def event(kind, g):
            e = lambda t, x, y=y: g(*contact_quantities(p, body_fixed, c, k, x, y)[1:])
            e.terminal, e.kind = True, kind
            return e
        if k["can_lift"]:
            events.append(event("contact", lambda v, s, load: load))
        if np.isfinite(k["bump"][0]):
            events.append(event("bump", lambda v, s, load: k["bump"][0] - s))
        if np.isfinite(k["rebound"][0]):
            events.append(event("rebound", lambda v, s, load: s + k["rebound"][0]))
        if len({c["c_comp_low"], c["c_comp_high"], c["c_reb_low"], c["c_reb_high"]}) > 1:
            for knee in (-c["v_reb_knee"], 0.0, c["v_comp_knee"]):
                events.append(event("damper", lambda v, s, load, knee=knee: v - knee))
        just = []   # the events that stopped the last run: not looked for again just after it
        while t0 < end:
            if not np.any(f(t0, x)):
                # At rest with the road held, the state stays where it is until the road changes;
                # an event function resting on its zero (the damper's velocity at the knee v = 0)
                # would otherwise be found again at every instant.
                out[(times >= t0) & (times <= end)] = x
                t0 = end
                continue
            # A switch just found is a root at t0 itself: over the next microsecond (no law switches
            # back that fast) it is left out, so that it is not found again at once.
            t1 = min(end, t0 + 1e-6) if just else end
            watched = [e for i, e in enumerate(events) if i not in just]
            r = solve_ivp(f, (t0, t1), x, method="Radau", rtol=rtol, atol=1e-14, dense_output=True,
                          events=watched or None)
            assert r.success, r.message
            t1 = r.t[-1]
            inside = (times >= t0) & (times <= t1)
            if inside.any():
                out[inside] = r.sol(times[inside]).T
            just = []
            for e, te in zip(watched, r.t_events or []):
                switches.extend((float(t), e.kind) for t in te)
                if len(te) and r.status == 1 and te[-1] == t1:
                    just.append(events.index(e))
            x, t0 = r.y[:, -1], t1
    return out, switches
