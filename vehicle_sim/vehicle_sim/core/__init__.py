"""The ROS-free dynamics core (the model of Falcinelli and Inaudi, MODEL.md).

Where things are: kinematics.py (the linkages, "the geometric problem"),
kin_layout.py (named reads of the solved kinematics), mass_matrix.py (M and
the velocity terms h), loads.py (the generalized forces of the seven loads),
contact.py (wheel-ground contact and the tyre law's inputs; the laws in
tires/), powertrain.py (engine to wheels, brakes), dynamics.py (one
evaluation M u_dot = Q - h, assembled from those), integrators.py, model.py
(the Python face: VehicleModel), equilibrium.py, readout.py (what a user
reads at one state, one flat vector); the layouts of the packed
arrays are named next to them (state.py: state, input and outputs;
vehicle.py: vehicle parameters; powertrain.py: driveline parameters and
outputs).

Notation (after Drake's monogram notation, STYLE.md), used by every name
in the compiled code:

* Frames: I inertial (REP 105 ``odom``), S the step frame (I turned by the
  chassis yaw, origin at the chassis CG; the equations are written there),
  B the body (``base_link``, REP 103: x forward, y left, z up), and the parts
  of a corner: A any part, U the upright (it carries the wheel).
* Points: Bo the chassis CG (origin of B and S), Acm a part's centre of
  mass, Wo a wheel centre, P a contact point, P0 the lowest rim point, Eb and
  Ep an actuator's body and part ends, Si a half-shaft's inner joint.
* ``p_XQ_E``: position of point Q from point X (a frame letter stands for its
  origin), components in frame E; ``_E`` is left out when E is the frame X
  itself: ``p_BWo`` is the wheel centre from the chassis CG in B components,
  ``p_IB`` the chassis CG in I.
* ``v_XQ_E``: velocity of point Q measured in frame X, components in E
  (``v_IB_S``: the chassis CG's velocity in I, S components); ``w_XY_E``: angular
  velocity of frame Y in frame X (``w_IB_B``); ``a_``/``alpha_`` likewise for
  accelerations.
* ``R_XY``: orientation of frame Y in X; it turns Y components into X
  components (p_XQ_X = R_XY p_XQ_Y).
* Suspension derivatives, per corner j: ``Jv_BQ = d p_BQ / d beta_j``, the
  partial velocity of a point (v_BQ = Jv_BQ beta_dot_j; the paper's eq. 6),
  ``Jw_BA`` the partial angular velocity of part A (w_BA = Jw_BA beta_dot_j),
  ``dJv``, ``dJw`` their derivatives with respect to beta_j (kin_layout.py).
* ``I_AAcm_E``: rotational inertia of A about its CG, components in E.
* Directions (unit vectors) carry only the frame of their components:
  ``a_B`` a wheel's spin axis, ``n_I`` the ground normal, ``heading_B`` and
  ``lateral_B`` the contact frame.
* Generalized speeds u = [v_IB_S, w_IB_S, beta_dot] (state.GEN_*): M, Q and
  h have these rows.

Compiled code is cached by numba. Numba's cache does not notice when a
function *called* by a cached function changes in another file, so the cache
directory is keyed here by a hash of every source file of this package:
editing any of them starts a fresh cache instead of silently running stale
machine code.
"""
import hashlib
import os


def _cache_dir():
    here = os.path.dirname(os.path.realpath(__file__))
    h = hashlib.sha256()
    for root, dirs, files in os.walk(here):
        dirs[:] = sorted(d for d in dirs if d != "__pycache__")
        for f in sorted(files):
            if f.endswith(".py"):
                with open(os.path.join(root, f), "rb") as fh:
                    h.update(f.encode() + b"\0" + fh.read())
    base = os.environ.get("VEHICLE_SIM_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"),
        "vehicle_sim", "numba")
    return os.path.join(base, h.hexdigest()[:16])


if "NUMBA_CACHE_DIR" not in os.environ:
    os.environ["NUMBA_CACHE_DIR"] = _cache_dir()
    import sys
    if "numba" in sys.modules:          # numba already imported: its config is read
        import numba
        numba.config.CACHE_DIR = os.environ["NUMBA_CACHE_DIR"]
