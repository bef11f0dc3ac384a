"""Index layout of the arrays the N-element string kernel works on (structure of arrays).

Elements are numbered 0..N-1 from the top; spring j (0..N) joins node j-1 and node j, where
node -1 is the top drive and node N the BHA (Disk 2). The scalar part of the state (BHA, top
drive, block, time, hole depth) keeps layout.STATE_FIELDS in a vector of its own; its Disk 1
slots (x1 ... phi1_dot) mirror the bottom element, the one next to the BHA, after every call.
"""

from __future__ import annotations

# --- Element state: one row per quantity, one column per element ------------------------
ELEMENT_STATE_FIELDS = (
    "x", "y", "z", "phi",              # m, m, m, rad: lateral position, axial, rotation
    "x_dot", "y_dot", "z_dot", "phi_dot",
)
(E_X, E_Y, E_Z, E_PHI, E_VX, E_VY, E_VZ, E_W) = range(len(ELEMENT_STATE_FIELDS))
N_ELEMENT_STATE = len(ELEMENT_STATE_FIELDS)

# --- Coefficients per element (columns 0..N-1) or per spring (columns 0..N) -----------------
COEF_FIELDS = (
    "inv_J",            # 1/(kg m^2): reciprocal polar inertia of the element
    "inv_m",            # 1/kg
    "c_t",              # N m s/rad: torsional damping to the hole (mud), Eqs. 3, 18
    "c_a",              # N s/m: axial damping
    "c_b",              # N s/m: lateral damping
    "k_t",              # N m/rad: torsional spring j (N + 1 of them)
    "k_a",              # N/m: axial spring j (N + 1 of them)
    "kb0",              # N/m: lateral stiffness, diagonal (bending, or Table 2's k_b at N = 1)
    "kb1",              # N/m: coupling of element i with i + 1 (symmetric)
    "kb2",              # N/m: coupling of element i with i + 2 (symmetric)
    "clearance",        # m: radial clearance (hole diameter - D_p1) / 2 at the element
    "lateral_force",    # N: constant +y force, buoyancy minus weight times sin(inclination)
    "axial_force",      # N: constant +z force, weight minus buoyancy times cos(inclination)
)
(C_INV_J, C_INV_M, C_CT, C_CA, C_CB, C_KT, C_KA, C_KB0, C_KB1, C_KB2, C_CLEAR, C_FLAT,
 C_FAX) = range(len(COEF_FIELDS))
N_COEF = len(COEF_FIELDS)

# --- Scalars of the string (a small float64 vector beside layout's kernel parameters) -------
STRING_PARAM_FIELDS = (
    "substeps",         # BHA/bit steps of dt per string step (string_dt / dt)
    "string_dt",        # s
    "inv_J_bha", "inv_m_bha",     # 1/(kg m^2), 1/kg
    "c_t_bha", "c_a_bha",         # N m s/rad, N s/m: damping of the BHA
    "axial_drag",       # 1: wall friction along the pipe too (SimParams.axial_drag), else 0
)
(SP_SUB, SP_DT, SP_INV_J_BHA, SP_INV_M_BHA, SP_CT_BHA, SP_CA_BHA, SP_DRAG) = range(
    len(STRING_PARAM_FIELDS))
N_STRING_PARAMS = len(STRING_PARAM_FIELDS)

# --- Per-element loads of the latest string step (work and output rows) --------------------
ELEMENT_LOAD_FIELDS = (
    "torque",           # N m: torque in the spring above the element (twist, top leading)
    "tension",          # N: axial force in the spring above the element (tension positive)
    "F_n",              # N: wall normal force, Eq. 6
    "F_t",              # N: wall friction force, Eq. 9
    "penetration",      # m: beta - clearance, Eq. 4
)
(L_TORQUE, L_TENSION, L_FN, L_FT, L_PEN) = range(len(ELEMENT_LOAD_FIELDS))
N_ELEMENT_LOADS = len(ELEMENT_LOAD_FIELDS)
