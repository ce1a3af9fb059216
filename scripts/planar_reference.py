#!/usr/bin/env python3
"""Independent planar references for tribo's report (contract /work/shared/spec/interface.md).

Writes, for each case, tests/fixtures/reference/<case>/{mechanism.urdf, scenario.json,
expected.json[, trajectory.csv]}; tests/planar_reference.rs runs tribo on them and compares every
reported quantity. Python 3 + numpy only; CI does not run this script, the fixtures are committed.

The formulation is written here from the contract and textbook mechanics, not from tribo:

* kinematics in relative (joint) coordinates: the tree's forward kinematics, recursively, with
  exact velocities and accelerations (planar rigid-body kinematics: a_P = a_O + alpha x r -
  omega^2 r); a loop joint's closure (the two frames' origins coincide) is solved by Newton on the
  dependent joint coordinates, and its velocity and acceleration levels by implicit differentiation
  (G qdot = 0, G qddot = -(Gdot qdot), the latter evaluated by the recursion with qddot = 0);
* dynamics: per-body Newton-Euler in the plane, m a_c = sum F and J alpha = sum moments about the
  centre of mass. Unknowns: every joint's reaction of the parent on the child at the joint origin
  (revolute: a force; prismatic: the normal force and the moment) and the drive effort. Friction
  per contract 1.1 (friction circle r_f = R mu / sqrt(1 + mu^2), linear r_f = R mu, prismatic
  mu max(|N|, 2|M|/a), preload, <dynamics friction damping>), with
  T_f = -sign(omega_child - omega_parent) * magnitude - damping * (omega_child - omega_parent),
  on the child, opposite on the parent; solved by fixed-point iteration to 1e-15 relative.

Everything is computed in the mechanism's own plane (coordinates u, v, angles about the plane
normal) and mapped to the world by the root rotation R0 of the case.
"""

import json
import math
import os
import shutil

import numpy as np

G0 = 9.80665
HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "..", "tests", "fixtures", "reference")


def rot(phi):
    c, s = math.cos(phi), math.sin(phi)
    return np.array([[c, -s], [s, c]])


def cross2(w, r):
    """omega (scalar, about the normal) x r (2-vector)."""
    return np.array([-w * r[1], w * r[0]])


def cross_rf(r, f):
    return r[0] * f[1] - r[1] * f[0]


def sgn(x):
    return 0.0 if x == 0.0 else math.copysign(1.0, x)


# ------------------------------------------------------------------------------------------------
# Mechanism description
# ------------------------------------------------------------------------------------------------


class Link:
    """A moving link; collisions: (xyz, rpy, geometry XML) written as <collision> elements
    (they only feed pin radii and reaction arms derived from geometry)."""

    def __init__(self, name, mass, com, izz, collisions=()):
        self.name, self.mass, self.com, self.izz = name, mass, np.array(com, float), izz
        self.collisions = list(collisions)


def collision_xml(collisions, indent="    "):
    out = []
    for xyz, rpy, geom in collisions:
        out.append(indent + '<collision><origin xyz="%s" rpy="%s"/><geometry>%s</geometry>'
                   '</collision>' % (xyz, rpy, geom))
    return out


class Joint:
    """A planar joint. origin = (x, y, yaw) in the parent frame; for a loop joint also
    child_origin = (x, y, yaw) in the child frame. Revolute axis = axis_sign * plane normal;
    prismatic axis = unit 2-vector in the joint frame."""

    def __init__(self, name, kind, parent, child, origin, axis=1.0, child_origin=None, loop=False,
                 mu=None, pin_radius=None, model="friction_circle", preload=0.0,
                 reaction_arm=None, dyn_friction=0.0, damping=0.0, stiction=0.0,
                 from_geometry=False, z=0.0, child_z=0.0, mimic=None):
        self.name, self.kind, self.parent, self.child = name, kind, parent, child
        self.origin = origin
        self.axis = axis
        self.child_origin = child_origin or (0.0, 0.0, 0.0)
        # offsets along the plane normal (links in parallel planes): no effect on a planar
        # analysis, written into the URDF only
        self.z, self.child_z = z, child_z
        # (leader joint, multiplier, offset): q = multiplier q_leader + offset
        self.mimic = mimic
        self.loop = loop
        self.mu, self.pin_radius, self.model = mu, pin_radius, model
        self.preload, self.reaction_arm = preload, reaction_arm
        self.dyn_friction, self.damping = dyn_friction, damping
        self.stiction = stiction
        # pin_radius / reaction_arm left out of the tag: tribo derives them from <collision>
        self.from_geometry = from_geometry

    def sign(self, v):
        """sign(v), or the README's cubic ramp (v/vs)(3 - (v/vs)^2)/2 below the stiction
        velocity."""
        if self.stiction > 0.0 and abs(v) < self.stiction:
            x = v / self.stiction
            return x * (3.0 - x * x) / 2.0
        return sgn(v)

    def arm(self):
        if self.mu is None:
            return 0.0
        if self.model == "friction_circle":
            return self.pin_radius * self.mu / math.sqrt(1.0 + self.mu ** 2)
        return self.pin_radius * self.mu


class Mechanism:
    def __init__(self, name, links, joints, drive, r0=None, ground_collisions=()):
        self.name, self.links, self.joints, self.drive = name, links, joints, drive
        self.ground_collisions = list(ground_collisions)
        self.link = {l.name: l for l in links}
        self.tree = [j for j in joints if not j.loop]
        self.loops = [j for j in joints if j.loop]
        # tree joints in an order where every parent comes first
        order, known = [], {"ground"}
        while len(order) < len(self.tree):
            for j in self.tree:
                if j not in order and j.parent in known:
                    order.append(j)
                    known.add(j.child)
        self.tree = order
        self.r0 = np.eye(3) if r0 is None else np.array(r0, float)

    # ---- kinematics ----------------------------------------------------------------------------

    def frames(self, q, qd, qdd):
        """Link frames: name -> (p, phi, v, omega, a, alpha) in the plane."""
        st = {"ground": (np.zeros(2), 0.0, np.zeros(2), 0.0, np.zeros(2), 0.0)}
        for j in self.tree:
            p, phi, v, w, a, al = st[j.parent]
            x, y, yaw = j.origin
            R = rot(phi)
            o = np.array([x, y])
            if j.kind == "fixed":
                d, dd, ddd = o, np.zeros(2), np.zeros(2)
                cphi, cw, cal = phi + yaw, w, al
            elif j.kind == "revolute":
                s = j.axis
                d, dd, ddd = o, np.zeros(2), np.zeros(2)
                cphi = phi + yaw + s * q[j.name]
                cw = w + s * qd[j.name]
                cal = al + s * qdd[j.name]
            else:
                ax = rot(yaw) @ np.array(j.axis)
                d = o + ax * q[j.name]
                dd = ax * qd[j.name]
                ddd = ax * qdd[j.name]
                cphi, cw, cal = phi + yaw, w, al
            rd, rdd, rddd = R @ d, R @ dd, R @ ddd
            cp = p + rd
            cv = v + cross2(w, rd) + rdd
            ca = a + cross2(al, rd) - w * w * rd + 2.0 * cross2(w, rdd) + rddd
            st[j.child] = (cp, cphi, cv, cw, ca, cal)
        return st

    def link_z(self, name):
        """Offset of a link's frame along the plane normal (joint origins' z summed)."""
        for j in self.tree:
            if j.child == name:
                return j.z + self.link_z(j.parent)
        return 0.0

    @staticmethod
    def point(st, link, r):
        """World (plane) position, velocity and acceleration of point r (link frame) of link."""
        p, phi, v, w, a, al = st[link]
        rr = rot(phi) @ np.array(r[:2])
        return p + rr, v + cross2(w, rr), a + cross2(al, rr) - w * w * rr

    def closure(self, st, q, qd, qdd):
        """Position, velocity, acceleration of the loop closures (parent side minus child side)
        and of the mimic equations q_f - m q_l - offset = 0."""
        P, V, A = [], [], []
        for j in self.tree:
            if j.mimic is not None:
                lead, m, off = j.mimic
                P.append(q[j.name] - m * q[lead] - off)
                V.append(qd[j.name] - m * qd[lead])
                A.append(qdd[j.name] - m * qdd[lead])
        for j in self.loops:
            pp, pv, pa = self.point(st, j.parent, j.origin)
            cp, cv, ca = self.point(st, j.child, j.child_origin)
            if j.kind == "revolute":
                P += list(pp - cp)
                V += list(pv - cv)
                A += list(pa - ca)
                continue
            # prismatic: the frames keep their relative angle and the child's joint point stays
            # on the parent's axis line: n . (c - p) = 0 with n the axis normal (turning with the
            # parent at omega_p)
            _, php, _, wp, _, alp = st[j.parent]
            _, phc, _, wc, _, alc = st[j.child]
            u = rot(php + j.origin[2]) @ np.array(j.axis)
            n = np.array([-u[1], u[0]])
            nd, ndd = cross2(wp, n), cross2(alp, n) - wp * wp * n
            d, dd, ddd = cp - pp, cv - pv, ca - pa
            P += [phc + j.child_origin[2] - php - j.origin[2], float(n @ d)]
            V += [wc - wp, float(nd @ d + n @ dd)]
            A += [alc - alp, float(ndd @ d + 2.0 * nd @ dd + n @ ddd)]
        return np.array(P), np.array(V), np.array(A)

    def solve_kinematics(self, qdrive, qddrive, qdddrive, guess):
        names = [j.name for j in self.tree if j.kind != "fixed"]
        dep = [n for n in names if n != self.drive]
        zero = {j.name: 0.0 for j in self.tree}
        q = dict(guess)
        q[self.drive] = qdrive

        def G(q):
            cols = []
            for n in names:
                e = dict(zero)
                e[n] = 1.0
                cols.append(self.closure(self.frames(q, e, zero), q, e, zero)[1])
            return np.array(cols).T  # rows: closure equations, columns: joints

        for _ in range(100):
            g = self.closure(self.frames(q, zero, zero), q, zero, zero)[0]
            if np.max(np.abs(g)) < 1e-15 or (_ > 3 and np.max(np.abs(g)) < 1e-13):
                break
            Gm = G(q)
            dx = np.linalg.solve(Gm[:, [names.index(n) for n in dep]], -g)
            for n, d in zip(dep, dx):
                q[n] += d
        else:
            raise RuntimeError("no assembly")
        Gm = G(q)
        Gd = Gm[:, [names.index(n) for n in dep]]
        gdrv = Gm[:, names.index(self.drive)]
        qdv = np.linalg.solve(Gd, -gdrv * qddrive)
        qd = dict(zero)
        qd[self.drive] = qddrive
        for n, x in zip(dep, qdv):
            qd[n] = x
        qdd0 = dict(zero)
        qdd0[self.drive] = qdddrive
        h = self.closure(self.frames(q, qd, qdd0), q, qd, qdd0)[2]
        qddv = np.linalg.solve(Gd, -h)
        qdd = dict(qdd0)
        for n, x in zip(dep, qddv):
            qdd[n] = x
        return q, qd, qdd

    # ---- dynamics ------------------------------------------------------------------------------

    def joint_point(self, st, j):
        """The joint frame's origin (child side), its velocity."""
        if j.loop:
            p, v, _ = self.point(st, j.child, j.child_origin)
        else:
            p, _, v, _, _, _ = st[j.child]
        return p, v

    def prismatic_axis(self, st, j):
        """Unit axis of a prismatic joint in the plane (the parent's frame turns it)."""
        phi = st[j.parent][1]
        return rot(phi + j.origin[2]) @ np.array(j.axis)

    def rel_velocity(self, st, j):
        """Child relative to parent about/along the joint axis."""
        if j.kind == "fixed":
            return 0.0
        if j.kind == "revolute":
            return j.axis * (st[j.child][3] - st[j.parent][3])
        u = self.prismatic_axis(st, j)
        _, vc = self.joint_point(st, j)
        # the parent's material point coinciding with the joint point
        pp, phi, pv, pw, _, _ = st[j.parent]
        pc, _ = self.joint_point(st, j)
        vp = pv + cross2(pw, pc - pp)
        return float(u @ (vc - vp))

    def dynamics(self, st, gravity, loads):
        """Reactions, friction and drive effort. loads: list of (link, point-in-plane-world,
        force) applied forces (gravity excluded)."""
        bodies = [l.name for l in self.links]
        bi = {n: i for i, n in enumerate(bodies)}
        nb = len(bodies)
        # unknown layout: per joint 2 (revolute Fu, Fv; prismatic N, M), then the drive effort
        cols = {}
        k = 0
        for j in self.joints:
            cols[j.name] = k
            k += 3 if j.kind == "fixed" else 2
        kdrive = k
        # one multiplier per mimic equation: a torque (force) pair on the follower's joint, and
        # -multiplier times it on the leader's (its generalized force lambda * dc/dq)
        mimics = [j for j in self.tree if j.mimic is not None]
        kmimic = {j.name: kdrive + 1 + i for i, j in enumerate(mimics)}
        n = k + 1 + len(mimics)
        assert n == 3 * nb, (n, nb)
        drive = next(j for j in self.joints if j.name == self.drive)

        # right-hand side part independent of the reactions: inertia - applied forces
        b0 = np.zeros(3 * nb)
        for name in bodies:
            L = self.link[name]
            p, phi, v, w, a, al = st[name]
            rc = rot(phi) @ L.com
            ac = a + cross2(al, rc) - w * w * rc
            i = 3 * bi[name]
            b0[i:i + 2] += L.mass * ac - L.mass * gravity
            b0[i + 2] += L.izz * al
        for (link, pt, f) in loads:
            if link == "world":
                continue
            L = self.link[link]
            p, phi = st[link][0], st[link][1]
            c = p + rot(phi) @ L.com
            i = 3 * bi[link]
            b0[i:i + 2] -= f
            b0[i + 2] -= cross_rf(pt - c, f)

        def com(name):
            p, phi = st[name][0], st[name][1]
            return p + rot(phi) @ self.link[name].com

        def add_force(Amat, col, body, sign, pt, fdir):
            """Column col carries a force sign*fdir at pt on body (body may be ground)."""
            if body == "ground":
                return
            i = 3 * bi[body]
            Amat[i:i + 2, col] += sign * fdir
            Amat[i + 2, col] += sign * cross_rf(pt - com(body), fdir)

        def add_torque(Amat, col, body, sign):
            if body == "ground":
                return
            Amat[3 * bi[body] + 2, col] += sign

        A = np.zeros((n, n))
        for j in self.joints:
            c = cols[j.name]
            pt, _ = self.joint_point(st, j)
            if j.kind in ("revolute", "fixed"):
                for d, e in enumerate(np.eye(2)):
                    add_force(A, c + d, j.child, 1.0, pt, e)
                    add_force(A, c + d, j.parent, -1.0, pt, e)
                if j.kind == "fixed":
                    add_torque(A, c + 2, j.child, 1.0)
                    add_torque(A, c + 2, j.parent, -1.0)
            else:
                u = self.prismatic_axis(st, j)
                nrm = np.array([-u[1], u[0]])
                add_force(A, c, j.child, 1.0, pt, nrm)
                add_force(A, c, j.parent, -1.0, pt, nrm)
                add_torque(A, c + 1, j.child, 1.0)
                add_torque(A, c + 1, j.parent, -1.0)
        # drive effort on the child about/along its axis
        if drive.kind == "revolute":
            add_torque(A, kdrive, drive.child, drive.axis)
            add_torque(A, kdrive, drive.parent, -drive.axis)
        else:
            pt, _ = self.joint_point(st, drive)
            u = self.prismatic_axis(st, drive)
            add_force(A, kdrive, drive.child, 1.0, pt, u)
            add_force(A, kdrive, drive.parent, -1.0, pt, u)

        byname = {j.name: j for j in self.joints}

        def add_effort(Amat, col, j, scale):
            """A generalized force `scale` on joint j's coordinate."""
            if j.kind == "revolute":
                add_torque(Amat, col, j.child, scale * j.axis)
                add_torque(Amat, col, j.parent, -scale * j.axis)
            else:
                pt, _ = self.joint_point(st, j)
                u = self.prismatic_axis(st, j)
                add_force(Amat, col, j.child, scale, pt, u)
                add_force(Amat, col, j.parent, -scale, pt, u)

        for j in mimics:
            lead, m, _ = j.mimic
            add_effort(A, kmimic[j.name], j, 1.0)
            add_effort(A, kmimic[j.name], byname[lead], -m)

        relv = {j.name: self.rel_velocity(st, j) for j in self.joints}

        def friction_of(x):
            out = {}
            for j in self.joints:
                c = cols[j.name]
                if j.kind == "revolute":
                    load = j.arm() * math.hypot(x[c], x[c + 1])
                else:
                    N, M = x[c], x[c + 1]
                    if j.mu is None:
                        load = 0.0
                    elif j.reaction_arm is None:
                        load = j.mu * abs(N)
                    else:
                        load = j.mu * max(abs(N), 2.0 * abs(M) / j.reaction_arm)
                mag = load + (j.preload if j.mu is not None else 0.0) + j.dyn_friction
                vr = relv[j.name]
                out[j.name] = -j.sign(vr) * mag - j.damping * vr
            return out

        def friction_rhs(fr):
            b = np.zeros(n)
            for j in self.joints:
                f = fr[j.name]
                if j.kind == "fixed":
                    continue
                if j.kind == "revolute":
                    col = np.zeros((n, 1))
                    add_torque(col, 0, j.child, j.axis)
                    add_torque(col, 0, j.parent, -j.axis)
                else:
                    pt, _ = self.joint_point(st, j)
                    u = self.prismatic_axis(st, j)
                    col = np.zeros((n, 1))
                    add_force(col, 0, j.child, 1.0, pt, u)
                    add_force(col, 0, j.parent, -1.0, pt, u)
                b += col[:, 0] * f
            return b

        x = np.linalg.solve(A, b0)
        for it in range(1000):
            fr = friction_of(x)
            xn = np.linalg.solve(A, b0 - friction_rhs(fr))
            done = np.max(np.abs(xn - x)) <= 1e-15 * max(1.0, np.max(np.abs(xn)))
            x = xn
            if done and it > 0:
                break
        else:
            raise RuntimeError("friction iteration did not converge")
        fr = friction_of(x)
        # residual check of the Newton-Euler equations
        res = A @ x + friction_rhs(fr) - b0
        assert np.max(np.abs(res)) < 1e-9 * max(1.0, np.max(np.abs(b0))), res

        joints = {}
        for j in self.joints:
            c = cols[j.name]
            if j.kind == "fixed":
                F2, M = np.array([x[c], x[c + 1]]), x[c + 2]
            elif j.kind == "revolute":
                F2, M = np.array([x[c], x[c + 1]]), 0.0
            else:
                u = self.prismatic_axis(st, j)
                F2, M = x[c] * np.array([-u[1], u[0]]), x[c + 1]
            joints[j.name] = {
                "force": list(self.r0 @ np.array([F2[0], F2[1], 0.0])),
                "moment": list(self.r0 @ np.array([0.0, 0.0, M])),
                "friction": fr[j.name],
                "relative_velocity": relv[j.name],
            }
        return x[kdrive], joints


# ------------------------------------------------------------------------------------------------
# URDF writing
# ------------------------------------------------------------------------------------------------


def fmt(x):
    return repr(float(x))


def rotz3(yaw):
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def mat_to_rpy(R):
    """URDF roll-pitch-yaw of R = Rz(yaw) Ry(pitch) Rx(roll)."""
    pitch = math.asin(max(-1.0, min(1.0, -R[2, 0])))
    roll = math.atan2(R[2, 1], R[2, 2])
    yaw = math.atan2(R[1, 0], R[0, 0])
    return roll, pitch, yaw


def urdf_of(mech, comment=""):
    out = ['<?xml version="1.0"?>',
           "<!-- Generated by scripts/planar_reference.py: %s -->" % comment,
           '<robot name="%s" xmlns:tribo="urn:tribo:urdf:1">' % mech.name,
           ]
    if mech.ground_collisions:
        out.append('  <link name="ground">')
        out += collision_xml(mech.ground_collisions)
        out.append('  </link>')
    else:
        out.append('  <link name="ground"/>')
    for L in mech.links:
        out.append('  <link name="%s">' % L.name)
        if L.mass == 0.0:
            # a massless frame: no <inertial> (README, "Massless links")
            out += collision_xml(L.collisions)
            out.append('  </link>')
            continue
        out.append('    <inertial>')
        out.append('      <origin xyz="%s %s 0" rpy="0 0 0"/>' % (fmt(L.com[0]), fmt(L.com[1])))
        out.append('      <mass value="%s"/>' % fmt(L.mass))
        # out-of-plane inertias do not enter a planar analysis; consistent positive values
        out.append('      <inertia ixx="%s" ixy="0" ixz="0" iyy="%s" iyz="0" izz="%s"/>'
                   % (fmt(L.izz / 2), fmt(L.izz / 2 + 1e-6), fmt(L.izz)))
        out.append('    </inertial>')
        out += collision_xml(L.collisions)
        out.append('  </link>')

    def friction(j):
        s = []
        if j.mu is not None:
            attrs = 'mu="%s"' % fmt(j.mu)
            if j.kind == "revolute":
                if not j.from_geometry:
                    attrs += ' pin_radius="%s"' % fmt(j.pin_radius)
                if j.model != "friction_circle":  # the default
                    attrs += ' model="%s"' % j.model
            if j.reaction_arm is not None and not j.from_geometry:
                attrs += ' reaction_arm="%s"' % fmt(j.reaction_arm)
            if j.preload:
                attrs += ' preload="%s"' % fmt(j.preload)
            if j.stiction:
                attrs += ' stiction_velocity="%s"' % fmt(j.stiction)
            s.append('    <tribo:friction %s/>' % attrs)
        if j.dyn_friction or j.damping:
            s.append('    <dynamics friction="%s" damping="%s"/>'
                     % (fmt(j.dyn_friction), fmt(j.damping)))
        return s

    for j in mech.joints:
        x, y, yaw = j.origin
        if j.kind == "fixed":
            axis, typ = None, "fixed"
        elif j.kind == "revolute":
            axis = "0 0 %s" % fmt(j.axis)
            typ = "continuous" if not j.loop else "revolute"
        else:
            axis = "%s %s 0" % (fmt(j.axis[0]), fmt(j.axis[1]))
            typ = "prismatic"
        rpy = "0 0 %s" % fmt(yaw)
        if j.parent == "ground" and not j.loop:
            rpy = " ".join(fmt(a) for a in mat_to_rpy(mech.r0 @ rotz3(yaw)))
        tag = "tribo:loop_joint" if j.loop else "joint"
        out.append('  <%s name="%s" type="%s">' % (tag, j.name, typ))
        out.append('    <parent link="%s"/>' % j.parent)
        out.append('    <child link="%s"/>' % j.child)
        if j.parent == "ground" and not j.loop:
            # the root rotation maps the mechanism plane into the world
            o3 = mech.r0 @ np.array([x, y, 0.0])
            out.append('    <origin xyz="%s %s %s" rpy="%s"/>' % (fmt(o3[0]), fmt(o3[1]),
                                                              fmt(o3[2]), rpy))
        else:
            out.append('    <origin xyz="%s %s %s" rpy="%s"/>' % (fmt(x), fmt(y), fmt(j.z), rpy))
        if j.loop:
            cx, cy, cyaw = j.child_origin
            out.append('    <tribo:child_origin xyz="%s %s %s" rpy="0 0 %s"/>'
                       % (fmt(cx), fmt(cy), fmt(j.child_z), fmt(cyaw)))
        if axis is not None:
            out.append('    <axis xyz="%s"/>' % axis)
        if typ == "prismatic" and not j.loop:
            out.append('    <limit lower="-10" upper="10" effort="1e6" velocity="100"/>')
        out += friction(j)
        if j.mimic is not None:
            out.append('    <mimic joint="%s" multiplier="%s" offset="%s"/>'
                       % (j.mimic[0], fmt(j.mimic[1]), fmt(j.mimic[2])))
        out.append('  </%s>' % tag)
    out.append('</robot>')
    return "\n".join(out) + "\n"


# ------------------------------------------------------------------------------------------------
# Loads
# ------------------------------------------------------------------------------------------------


def interp_periodic(points, x, period):
    xs = [p[0] for p in points] + [points[0][0] + period]
    ys = [p[1] for p in points] + [points[0][1]]
    x = xs[0] + (x - xs[0]) % period
    for k in range(len(xs) - 1):
        if xs[k] <= x <= xs[k + 1]:
            t = (x - xs[k]) / (xs[k + 1] - xs[k])
            return ys[k] + t * (ys[k + 1] - ys[k])
    raise ValueError(x)


def interp_clamped(points, x):
    if x <= points[0][0]:
        return points[0][1]
    if x >= points[-1][0]:
        return points[-1][1]
    for (x0, y0), (x1, y1) in zip(points, points[1:]):
        if x0 <= x <= x1:
            return y0 + (x - x0) / (x1 - x0) * (y1 - y0)
    raise ValueError(x)


def applied_loads(mech, st, scen_loads, drive_pos, time):
    """(link, plane point, plane force) list from the scenario's loads (world vectors mapped into
    the plane by R0^T; the out-of-plane part is dropped, as a planar model does)."""
    r0t = mech.r0.T
    out = []
    for ld in scen_loads:
        if "spring" in ld:
            s = ld["spring"]
            ends = []
            for e in (s["a"], s["b"]):
                pt = e.get("point", [0.0, 0.0, 0.0])
                if e["link"] == "world":
                    p3 = r0t @ np.array(pt)
                    ends.append((e["link"], p3[:2], np.zeros(2), p3[2]))
                else:
                    p, v, _ = Mechanism.point(st, e["link"], pt)
                    ends.append((e["link"], p, v, mech.link_z(e["link"]) + pt[2]))
            (la, pa, va, za), (lb, pb, vb, zb) = ends
            # the spring's length is the 3-D distance (points in parallel planes keep a constant
            # offset along the normal); its in-plane part pulls the points together
            d = pb - pa
            l = math.sqrt(float(d @ d) + (zb - za) ** 2)
            ldot = float(d @ (vb - va)) / l
            t = s["stiffness"] * (l - s["rest_length"]) + s.get("damping", 0.0) * ldot
            out.append((la, pa, t * d / l))
            out.append((lb, pb, -t * d / l))
            continue
        link = ld["link"]
        pt = ld.get("point", [0.0, 0.0, 0.0])
        p, _, _ = Mechanism.point(st, link, pt)
        if "force" in ld:
            f3 = np.array(ld["force"])
        else:
            m = ld["magnitude"]
            if m["against"] == "angle" and m.get("unit") == "mm":
                # a prismatic drive's position: clamped at the ends by default
                y = interp_clamped(m["points"], drive_pos * 1000.0)
            elif m["against"] == "angle":
                per = {"deg": 360.0, "rev": 1.0, "rad": 2.0 * math.pi}[m.get("unit", "rad")]
                x = drive_pos * per / (2.0 * math.pi)
                y = interp_periodic(m["points"], x, per)
            else:
                assert m["against"] == "time" and m.get("unit") == "ms"
                assert m.get("periodic") is False
                y = interp_clamped(m["table"], time * 1000.0)
            dirn = np.array(ld["direction"], float)
            dirn = dirn / np.linalg.norm(dirn)
            f3 = m.get("scale", 1.0) * y * dirn
        out.append((link, p, (r0t @ f3)[:2]))
    return out


# ------------------------------------------------------------------------------------------------
# Running a case
# ------------------------------------------------------------------------------------------------


def run_case(mech, scenario, samples, guess):
    """samples: list of (time, q, qd, qdd) of the drive. Returns the expected report steps."""
    grav3 = np.array(scenario.get("gravity", [0.0, 0.0, -G0]))
    gravity = (mech.r0.T @ grav3)[:2]
    steps = []
    q = dict(guess)
    # assemble the first sample by continuation from the URDF configuration (drive at 0), so
    # that the branch is the one the URDF's configuration is on
    q0 = samples[0][1]
    m = int(math.ceil(abs(q0) / 0.05))
    for i in range(1, m):
        q, _, _ = mech.solve_kinematics(q0 * i / m, 0.0, 0.0, q)
    for k, (t, qa, qv, qacc) in enumerate(samples):
        q, qd, qdd = mech.solve_kinematics(qa, qv, qacc, q)
        st = mech.frames(q, qd, qdd)
        loads = applied_loads(mech, st, scenario.get("loads", []), qa, t)
        effort, joints = mech.dynamics(st, gravity, loads)
        steps.append({"index": k, "time": t, "drive_positions": {mech.drive: qa},
                      "drive_efforts": {mech.drive: effort}, "joints": joints})
        # Taylor prediction for the next assembly guess
        if k + 1 < len(samples):
            dt = samples[k + 1][0] - t
            q = {n: q[n] + qd[n] * dt + 0.5 * qdd[n] * dt * dt for n in q}
    return steps


def strip_tables(scenario):
    """The scenario as written: a CSV-backed magnitude's in-memory table removed."""
    out = json.loads(json.dumps(scenario))
    for ld in out.get("loads", []):
        ld.get("magnitude", {}).pop("table", None)
    return out


def constant_speed(speed, start, step, steps):
    return [(k * step / speed, start + k * step, speed, 0.0) for k in range(steps)]


def write_case(name, mech, scenario, samples, guess, comment="",
               files=None, tolerance=1e-9, extra=None, gravity=None):
    d = os.path.join(OUT, name)
    if os.path.isdir(d):
        shutil.rmtree(d)
    os.makedirs(d)
    with open(os.path.join(d, "mechanism.urdf"), "w") as f:
        f.write(urdf_of(mech, comment))
    with open(os.path.join(d, "scenario.json"), "w") as f:
        json.dump(strip_tables(scenario), f, indent=2)
        f.write("\n")
    for fname, text in (files or {}).items():
        with open(os.path.join(d, fname), "w") as f:
            f.write(text)
    solved = dict(scenario)
    if gravity is not None:  # given on the command line
        solved["gravity"] = gravity
    steps = run_case(mech, solved, samples, guess)
    expected = {"case": name, "description": comment, "tolerance": tolerance, "warnings": [],
                "args": [], "steps": steps}
    expected.update(extra or {})
    with open(os.path.join(d, "expected.json"), "w") as f:
        json.dump(expected, f, indent=1)
        f.write("\n")
    print("%-28s %3d samples" % (name, len(steps)))
    return steps


# ------------------------------------------------------------------------------------------------
# The mechanisms
# ------------------------------------------------------------------------------------------------

# Four-bar (crank-rocker): ground 0.30, crank 0.08, coupler 0.28, rocker 0.20 (robots/four_bar).
FB_YAW_COUPLER = 0.789013897
FB_YAW_ROCKER = 1.684678691


def four_bar(name, r0=None, friction=True):
    links = [Link("crank", 0.157, (0.04, 0.003), 9.191e-5),
             Link("coupler", 0.5495, (0.14, -0.01), 3.6187e-3),
             Link("rocker", 0.3925, (0.1, 0.005), 1.3288e-3)]
    f = friction
    joints = [
        Joint("crank_joint", "revolute", "ground", "crank", (0.0, 0.0, 0.0),
              mu=0.2 if f else None, pin_radius=0.01, model="friction_circle"),
        # the coupler sits in a parallel plane 1 cm above the crank and the rocker
        Joint("coupler_joint", "revolute", "crank", "coupler", (0.08, 0.0, FB_YAW_COUPLER), z=0.01,
              mu=0.15 if f else None, pin_radius=0.012, model="linear",
              dyn_friction=0.03 if f else 0.0, damping=0.002 if f else 0.0),
        Joint("rocker_joint", "revolute", "ground", "rocker", (0.3, 0.0, FB_YAW_ROCKER),
              mu=0.25 if f else None, pin_radius=0.008, model="friction_circle",
              preload=0.05 if f else 0.0),
        # the loop joint's axis is -z: friction and relative velocity are about -z
        Joint("rocker_pin", "revolute", "coupler", "rocker", (0.28, 0.0, 0.0), axis=-1.0,
              child_origin=(0.2, 0.0, 0.0), child_z=0.01, loop=True,
              mu=0.3 if f else None, pin_radius=0.01, model="linear"),
    ]
    mech = Mechanism(name, links, joints, "crank_joint", r0)
    return mech


def slider_crank(name, arm=0.06, preload=15.0):
    links = [Link("crank", 2.26, (0.0381, 0.0), 0.00544),
             Link("rod", 3.36, (0.143, 0.004), 0.048),
             # piston: centre of mass off the pin and off the axis, so the slider carries a moment
             Link("piston", 2.72, (0.02, 0.012), 0.005)]
    joints = [
        Joint("crank_joint", "revolute", "ground", "crank", (0.0, 0.0, 0.0),
              mu=0.3, pin_radius=0.025),
        Joint("crank_pin", "revolute", "crank", "rod", (0.0762, 0.0, 0.0),
              mu=0.3, pin_radius=0.025, model="linear"),
        Joint("slider", "prismatic", "ground", "piston", (0.3622, 0.0, 0.0), axis=(1.0, 0.0),
              mu=0.3, reaction_arm=arm, preload=preload, dyn_friction=4.0, damping=0.7),
        # the pin sits 0.03 m behind the piston's frame origin
        Joint("piston_pin", "revolute", "rod", "piston", (0.286, 0.0, 0.0),
              child_origin=(-0.03, 0.0, 0.0), loop=True, mu=0.3, pin_radius=0.025),
    ]
    return Mechanism(name, links, joints, "crank_joint")


def four_bar_geared(name):
    """The four-bar with a gear on the ground at (-0.12, 0.05) geared to the crank by a <mimic>
    (q_gear = -0.5 q_crank + 0.3), with friction in its bearing and a load on it."""
    mech = four_bar(name)
    links = mech.links + [Link("gear", 0.6, (0.01, 0.0), 8e-4)]
    joints = mech.joints + [
        Joint("gear_joint", "revolute", "ground", "gear", (-0.12, 0.05, 0.0),
              mu=0.2, pin_radius=0.012, mimic=("crank_joint", -0.5, 0.3))]
    return Mechanism(name, links, joints, "crank_joint")


def quick_return(name):
    """Inverted slider-crank (quick return): crank O-A (0.1 m, driven, axis -z) about the origin
    with a counterweight welded to it (a fixed joint), rocker pivoted at C = (0, -0.25), a massless
    block (no <inertial>)
    sliding on the rocker along a line through A tilted from the rocker, pinned to the crank at A.
    All tree joints at 0 close the loop: the block sits at A."""
    cx, cy, r = 0.0, -0.25, 0.1
    yaw = math.atan2(0.0 - cy, r - cx)
    d0 = math.hypot(r - cx, 0.0 - cy)
    links = [Link("crank", 0.4, (0.05, 0.0), 4e-4),
             # a cylinder at the pivot whose axis is not the joint's: not a pin
             Link("rocker", 1.1, (0.22, 0.004), 0.02,
                  collisions=[("0 0 0", "1.5707963267948966 0 0",
                               '<cylinder radius="0.03" length="0.02"/>')]),
             Link("block", 0.0, (0.0, 0.0), 0.0),  # massless
             Link("counterweight", 0.8, (0.01, 0.02), 6e-4)]
    joints = [
        # the driven joint's axis is -z: the crank turns clockwise for a positive drive speed
        Joint("crank_joint", "revolute", "ground", "crank", (0.0, 0.0, 0.0), axis=-1.0,
              mu=0.1, pin_radius=0.01),
        Joint("counterweight_joint", "fixed", "crank", "counterweight", (-0.04, 0.005, 0.4)),
        # pin radius from the ground's cylinder at the pivot (the child's is not along the axis)
        Joint("rocker_joint", "revolute", "ground", "rocker", (cx, cy, yaw),
              mu=0.2, pin_radius=0.015, stiction=1.5, from_geometry=True, preload=0.2,
              dyn_friction=0.1, damping=0.004),
        # the slide's axis is tilted 16.26 deg from the rocker in the joint frame
        Joint("block_slide", "prismatic", "rocker", "block", (d0, 0.0, 0.0), axis=(0.96, 0.28),
              mu=0.25, reaction_arm=0.04, stiction=0.05),
        Joint("crank_pin", "revolute", "crank", "block", (r, 0.0, 0.0), loop=True,
              mu=0.2, pin_radius=0.01, model="linear"),
    ]
    return Mechanism(name, links, joints, "crank_joint", ground_collisions=[
        ("%s %s 0" % (fmt(cx), fmt(cy)), "0 0 0", '<cylinder radius="0.015" length="0.02"/>')])


def slider_driven(name):
    """A slider-crank driven at the piston. All tree joints at 0 close the loop with the crank
    at 1.2 rad, away from the dead points. Friction parameters from geometry: the crank pin's
    radius from the rod's cylinder at its origin (the child's), the piston pin's from the rod's
    cylinder at its far end (the parent's: the piston has only a box), the slider's reaction arm
    from the piston's box along the axis; the main bearing has only <dynamics>."""
    r, l, th0 = 0.0762, 0.286, 1.2
    rod = -math.asin(r * math.sin(th0) / l)
    x0 = r * math.cos(th0) + l * math.cos(rod)
    cyl = '<cylinder radius="0.02" length="0.03"/>'
    links = [Link("crank", 2.26, (0.0381, 0.0), 0.00544),
             Link("rod", 3.36, (0.143, 0.0), 0.048,
                  collisions=[("0 0 0", "0 0 0", cyl), ("%s 0 0" % fmt(l), "0 0 0", cyl)]),
             Link("piston", 2.72, (0.01, -0.005), 0.005,
                  collisions=[("0.01 0 0", "0 0 0", '<box size="0.08 0.05 0.05"/>')])]
    joints = [
        Joint("crank_joint", "revolute", "ground", "crank", (0.0, 0.0, th0),
              dyn_friction=0.3, damping=0.002),
        Joint("crank_pin", "revolute", "crank", "rod", (r, 0.0, rod - th0),
              mu=0.2, pin_radius=0.02, from_geometry=True),
        Joint("slider", "prismatic", "ground", "piston", (x0, 0.0, 0.0), axis=(1.0, 0.0),
              mu=0.15, reaction_arm=0.08, from_geometry=True),
        Joint("piston_pin", "revolute", "rod", "piston", (l, 0.0, -rod), loop=True,
              mu=0.2, pin_radius=0.02, from_geometry=True),
    ]
    return Mechanism(name, links, joints, "slider")


def slider_crank_loop(name):
    """A slider-crank whose slider is the loop joint (ground -> piston, prismatic) and whose
    piston pin is a tree joint: the reaction's point is the child's joint point, which slides
    away from the parent's joint frame origin. All tree joints at 0: top dead centre, the loop
    closed (the parent-side origin sits 0.05 m beyond the piston's joint point on the axis)."""
    links = [Link("crank", 2.26, (0.0381, 0.0), 0.00544),
             Link("rod", 3.36, (0.143, 0.0), 0.048),
             Link("piston", 2.72, (0.015, 0.004), 0.005)]
    joints = [
        Joint("crank_joint", "revolute", "ground", "crank", (0.0, 0.0, 0.0),
              mu=0.3, pin_radius=0.025),
        Joint("crank_pin", "revolute", "crank", "rod", (0.0762, 0.0, 0.0),
              mu=0.3, pin_radius=0.025),
        Joint("piston_pin", "revolute", "rod", "piston", (0.286, 0.0, 0.0),
              mu=0.3, pin_radius=0.025),
        # joint frame in the piston at (0.01, 0): q = 0 when it is 0.05 m short of the
        # parent-side origin, which the assembly does not need
        Joint("slider", "prismatic", "ground", "piston", (0.4222, 0.0, 0.0), axis=(1.0, 0.0),
              child_origin=(0.01, 0.0, 0.0), loop=True, mu=0.2, reaction_arm=0.07),
    ]
    return Mechanism(name, links, joints, "crank_joint")


def main():
    os.makedirs(OUT, exist_ok=True)
    rpm = 2.0 * math.pi / 60.0
    deg = math.pi / 180.0

    # All tree joints at 0 close the four-bar's loop (the yaws of robots/four_bar.urdf).
    fb_guess = {"crank_joint": 0.0, "coupler_joint": 0.0, "rocker_joint": 0.0}

    # 1. four-bar, x-y plane, friction in all four joints, both revolute models, preload,
    #    <dynamics>, a -z loop axis, an offset load, springs link-link and link-world.
    mech = four_bar("four_bar_friction")
    scen = {
        "schema": "tribo.scenario/1",
        "gravity": [0.0, -G0, 0.0],
        "drive": {"joint": "crank_joint", "speed": "150rpm", "start": "7deg", "step": "10deg",
                  "steps": 36},
        "loads": [
            # out of the plane: z parts dropped by the planar model (warning load_out_of_plane)
            {"link": "coupler", "force": [12.0, -35.0, 6.0], "point": [0.2, 0.03, 0.015]},
            {"link": "crank", "force": [0.0, 4.0, 0.0]},
            {"spring": {"a": {"link": "crank", "point": [0.06, 0.0, 0.0]},
                        "b": {"link": "rocker", "point": [0.15, 0.01, 0.0]},
                        "stiffness": 300.0, "rest_length": 0.2, "damping": 2.0}},
            {"spring": {"a": {"link": "coupler", "point": [0.14, 0.0, 0.0]},
                        "b": {"link": "world", "point": [0.14, 0.40, 0.0]},
                        "stiffness": 400.0, "rest_length": 0.30, "damping": 5.0}},
        ],
    }
    write_case("four_bar_friction", mech, scen, constant_speed(150 * rpm, 7 * deg, 10 * deg, 36),
               fb_guess, comment="four-bar, friction in every joint (both revolute models, "
               "preload, <dynamics>, a -z loop axis), offset loads (one out of the plane), two "
               "spring-dampers, the coupler in a parallel plane",
               # the offset load, and the coupler-world spring whose ends are 1 cm apart along
               # the normal
               extra={"warnings": ["load_out_of_plane", "load_out_of_plane"]})

    # the same with the scenario's drive and gravity overridden on the command line
    scen_flags = json.loads(json.dumps(scen))
    scen_flags["drive"] = {"joint": "crank_joint", "speed": "40rpm", "start": "1deg",
                           "step": "3deg", "steps": 5}
    scen_flags["gravity"] = [0.0, 0.0, -G0]
    write_case("four_bar_flags", mech, scen_flags,
               constant_speed(150 * rpm, 7 * deg, 10 * deg, 36), fb_guess,
               comment="four_bar_friction with its drive and gravity given by command-line "
               "flags that override the scenario's",
               extra={"warnings": ["load_out_of_plane", "load_out_of_plane"],
                      "args": ["--drive", "crank_joint=150rpm", "--start", "7deg", "--step",
                               "10deg", "--steps", "36", "--gravity", "0,-9.80665,0"]},
               gravity=[0.0, -G0, 0.0])

    # only the springs: the coupler-world one joins parallel planes (warning load_out_of_plane)
    scen_springs = {"schema": "tribo.scenario/1", "gravity": [0.0, -G0, 0.0],
                    "drive": scen["drive"],
                    "loads": [ld for ld in scen["loads"] if "spring" in ld]}
    write_case("four_bar_spring_planes", mech, scen_springs,
               constant_speed(150 * rpm, 7 * deg, 10 * deg, 36), fb_guess,
               comment="four-bar with spring-dampers only, one joining the coupler's plane "
               "(1 cm above) to a world point in the crank's plane",
               extra={"warnings": ["load_out_of_plane"]})

    # a <mimic>: a gear driven through the crank (the mimic's torque is part of neither joint's
    # reported reaction)
    mech = four_bar_geared("four_bar_geared")
    scen_g = {"schema": "tribo.scenario/1", "gravity": [0.0, -G0, 0.0],
              "drive": {"joint": "crank_joint", "speed": "150rpm", "start": "7deg",
                        "step": "10deg", "steps": 36},
              "loads": [{"link": "gear", "force": [0.0, -40.0, 0.0], "point": [0.05, 0.0, 0.0]},
                        {"link": "rocker", "force": [5.0, -20.0, 0.0], "point": [0.2, 0.0, 0.0]}]}
    write_case("four_bar_geared", mech, scen_g,
               constant_speed(150 * rpm, 7 * deg, 10 * deg, 36),
               dict(fb_guess, gear_joint=0.3),
               comment="four-bar with a gear geared to the crank by <mimic>, friction in every "
               "joint")

    # 2. four-bar in the vertical x-z plane (axes along -y world) under the default gravity,
    #    a tabulated load against the crank angle with a direction, periodic past 360 deg.
    r0 = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])  # rpy (pi/2, 0, 0)
    mech = four_bar("four_bar_vertical", r0=r0)
    scen = {
        "schema": "tribo.scenario/1",
        "drive": {"joint": "crank_joint", "speed": "-90rpm", "start": "300deg", "step": "-13deg",
                  "steps": 40},
        "loads": [
            {"link": "rocker", "point": [0.18, 0.02, 0.0], "direction": [0.6, 0.0, -0.8],
             "magnitude": {"points": [[0.0, 10.0], [45.0, 60.0], [170.0, -20.0], [290.0, 35.0]],
                           "against": "angle", "unit": "deg", "scale": 1.5}},
            {"spring": {"a": {"link": "coupler", "point": [0.14, 0.0, 0.0]},
                        "b": {"link": "world", "point": [0.14, 0.0, 0.40]},
                        "stiffness": 250.0, "rest_length": 0.25, "damping": 3.0}},
        ],
    }
    write_case("four_bar_vertical", mech, scen,
               constant_speed(-90 * rpm, 300 * deg, -13 * deg, 40), fb_guess,
               comment="four-bar in the world x-z plane (root rpy pi/2 0 0), default gravity in "
               "the plane, a tabulated load against the crank angle (periodic, negative speed)",
               # the spring joins the coupler's plane to a world point 1 cm off it
               extra={"warnings": ["load_out_of_plane"]})

    # 3. the same four-bar in the x-y plane under the default gravity: out of the plane, so it
    #    does no work in a planar analysis (warning gravity_out_of_plane).
    mech = four_bar("four_bar_default_gravity")
    scen = {"schema": "tribo.scenario/1",
            "drive": {"joint": "crank_joint", "speed": "1200deg/s", "start": 0.08726646259971647,
                      "step": "15deg",
                      "steps": 24},
            "loads": [{"link": "rocker", "force": [0.0, -20.0, 0.0], "point": [0.2, 0.0, 0.0]}]}
    write_case("four_bar_default_gravity", mech, scen,
               constant_speed(200 * rpm, 5 * deg, 15 * deg, 24), fb_guess,
               comment="four-bar in the x-y plane under the default gravity (out of the plane)",
               extra={"warnings": ["gravity_out_of_plane"]})

    # 4. slider-crank: the slider with reaction_arm, preload and <dynamics>; piston centre of
    #    mass off the axis, its pin behind the frame origin; an offset load on the piston.
    mech = slider_crank("slider_crank_arm")
    sc_guess = {"crank_joint": 0.0, "crank_pin": 0.0, "slider": 0.03}
    scen = {"schema": "tribo.scenario/1",
            "gravity": [0.0, -G0, 0.0],
            "drive": {"joint": "crank_joint", "speed": "1500rpm", "start": "2.5deg",
                      "step": "5deg", "steps": 72},
            "loads": [{"link": "piston", "force": [-2500.0, 300.0, 0.0],
                       "point": [0.04, 0.025, 0.0]}]}
    write_case("slider_crank_arm", mech, scen,
               constant_speed(1500 * rpm, 2.5 * deg, 5 * deg, 72), sc_guess,
               comment="slider-crank, slider with reaction_arm, preload and <dynamics>, offset "
               "piston centre of mass and load")

    # quick return: a prismatic joint on a turning link (relative velocity and friction of the
    # block on the rocker), stiction ramps on the rocker pivot and on the slide.
    mech = quick_return("quick_return")
    scen = {"schema": "tribo.scenario/1", "gravity": [0.0, -G0, 0.0],
            "drive": {"joint": "crank_joint", "speed": "1rev/s", "start": "3deg", "step": "10deg",
                      "steps": 36},
            "loads": [{"link": "rocker", "force": [-30.0, 0.0, 0.0], "point": [0.4, 0.0, 0.0]},
                      {"link": "block", "force": [0.0, -8.0, 0.0], "point": [0.01, 0.005, 0.0]}]}
    write_case("quick_return", mech, scen, constant_speed(60 * rpm, 3 * deg, 10 * deg, 36),
               {"crank_joint": 0.0, "rocker_joint": 0.0, "block_slide": 0.0},
               comment="inverted slider-crank: a block sliding on a turning rocker, stiction "
               "ramps on the rocker pivot and the slide")

    # a prismatic drive; a load tabulated against time (CSV, a named column, ms, clamped)
    mech = slider_driven("slider_driven")
    table = [[10.0, 100.0], [30.0, -250.0], [55.0, 400.0], [80.0, 50.0]]
    csvt = ["t_ms,other,p"] + ["%s,%s,%s" % (fmt(x), fmt(-x), fmt(y)) for x, y in table]
    scen = {"schema": "tribo.scenario/1", "gravity": [0.0, -G0, 0.0],
            "drive": {"joint": "slider", "speed": "-50cm/s", "start": "-0.2cm", "step": "-4mm",
                      "steps": 15},
            "loads": [{"link": "piston", "point": [0.02, 0.01, 0.0], "direction": [-1.0, 0.2, 0.0],
                       "magnitude": {"csv": "load.csv", "against": "time", "unit": "ms",
                                     "column": "p", "scale": 2.0, "periodic": False,
                                     "table": table}},
                      # against the slider's position in mm, clamped beyond -40 mm
                      {"link": "rod", "point": [0.1, 0.0, 0.0], "direction": [0.0, 1.0, 0.0],
                       "magnitude": {"points": [[-40.0, 60.0], [-20.0, -30.0], [0.0, 10.0]],
                                     "against": "angle", "unit": "mm"}}]}
    write_case("slider_driven", mech, scen,
               constant_speed(-0.5, -0.002, -0.004, 15),
               {"crank_joint": 0.0, "crank_pin": 0.0, "slider": 0.0},
               comment="slider-crank driven at the piston (a prismatic drive), a load tabulated "
               "against time from a CSV column, clamped",
               files={"load.csv": "\n".join(csvt) + "\n"})

    mech = slider_crank_loop("slider_crank_loop")
    scen = {"schema": "tribo.scenario/1", "gravity": [0.0, -G0, 0.0],
            "drive": {"joint": "crank_joint", "speed": "1000rpm", "start": "4deg", "step": "10deg",
                      "steps": 36},
            "loads": [{"link": "piston", "force": [-1500.0, 0.0, 0.0], "point": [0.05, 0.02, 0.0]}]}
    write_case("slider_crank_loop", mech, scen,
               constant_speed(1000 * rpm, 4 * deg, 10 * deg, 36),
               {"crank_joint": 0.0, "crank_pin": 0.0, "piston_pin": 0.0},
               comment="slider-crank whose slider is a prismatic loop joint with a reaction arm; "
               "the reaction is reported at the child's joint point")

    # 5./6. trajectory CSV drive of the four-bar: an analytic crank motion
    #    theta(t) = a + b t + c sin(w t), on a non-uniform grid starting at t0 = 0.2 s.
    a_, b_, c_, w_ = 0.3, 9.0, 0.8, 7.0

    def th(t):
        return a_ + b_ * t + c_ * math.sin(w_ * t)

    def thd(t):
        return b_ + c_ * w_ * math.cos(w_ * t)

    def thdd(t):
        return -c_ * w_ * w_ * math.sin(w_ * t)

    times = [0.2 + 0.01 * k + 0.002 * math.sin(1.3 * k) for k in range(40)]
    t0 = times[0]
    csv = ["time,crank_joint,crank_joint.vel,crank_joint.acc"]
    for t in times:
        csv.append("%s,%s,%s,%s" % (fmt(t), fmt(th(t)), fmt(thd(t)), fmt(thdd(t))))
    mech = four_bar("four_bar_trajectory")
    scen = {"schema": "tribo.scenario/1", "gravity": [0.0, -G0, 0.0],
            "trajectory": {"csv": "trajectory.csv"},
            "loads": [{"link": "coupler", "force": [12.0, -35.0, 0.0], "point": [0.2, 0.03, 0.0]},
                      # against the trajectory's angle, in revolutions (periodic, period 1 rev)
                      {"link": "rocker", "point": [0.2, 0.0, 0.0], "direction": [0.0, 1.0, 0.0],
                       "magnitude": {"points": [[0.1, 5.0], [0.45, -15.0], [0.8, 30.0]],
                                     "against": "angle", "unit": "rev"}},
                      # against time: the report's time, from 0 at the first sample although the
                      # CSV's clock starts at 0.2 s (clamped, in ms)
                      {"link": "crank", "point": [0.08, 0.0, 0.0], "direction": [1.0, 0.0, 0.0],
                       "magnitude": {"points": [[50.0, 0.0], [150.0, 25.0], [300.0, -10.0]],
                                     "against": "time", "unit": "ms", "periodic": False,
                                     "table": [[50.0, 0.0], [150.0, 25.0], [300.0, -10.0]]}}]}
    write_case("four_bar_trajectory", mech, scen,
               [(t - t0, th(t), thd(t), thdd(t)) for t in times], fb_guess,
               comment="four-bar driven by a CSV trajectory with .vel and .acc columns "
               "(analytic, non-uniform grid from t = 0.2 s)",
               files={"trajectory.csv": "\n".join(csv) + "\n"})

    # Without the derivative columns: the README's three-point parabola, central inside and
    # one-sided at the ends, applied to positions then to velocities.
    def parabola_derivs(ts, ys):
        n = len(ts)
        out = []
        for i in range(n):
            k = min(max(i - 1, 0), n - 3)
            x0, x1, x2 = ts[k:k + 3]
            y0, y1, y2 = ys[k:k + 3]
            x = ts[i]
            # derivative of the Lagrange parabola through the three points at x
            d0 = (2 * x - x1 - x2) / ((x0 - x1) * (x0 - x2))
            d1 = (2 * x - x0 - x2) / ((x1 - x0) * (x1 - x2))
            d2 = (2 * x - x0 - x1) / ((x2 - x0) * (x2 - x1))
            out.append(y0 * d0 + y1 * d1 + y2 * d2)
        return out

    pos = [th(t) for t in times]
    vel = parabola_derivs(times, pos)
    acc = parabola_derivs(times, vel)
    csv = ["time,crank_joint"] + ["%s,%s" % (fmt(t), fmt(th(t))) for t in times]
    # The documented bound on the velocity: h^2 |q'''| / 6 inside, h^2 |q'''| / 3 at the ends,
    # h the local step; |q'''| <= c w^3.
    bounds = []
    for i in range(len(times)):
        k = min(max(i - 1, 0), len(times) - 3)
        h = max(times[k + 1] - times[k], times[k + 2] - times[k + 1])
        bounds.append(h * h * c_ * w_ ** 3 / (3.0 if i in (0, len(times) - 1) else 6.0))
    mech = four_bar("four_bar_trajectory_positions")
    write_case("four_bar_trajectory_positions", mech, scen,
               [(t - t0, p, v, ac) for t, p, v, ac in zip(times, pos, vel, acc)], fb_guess,
               comment="four-bar driven by a CSV trajectory of positions only: the reference "
               "differentiates as the README documents (three-point parabola)",
               files={"trajectory.csv": "\n".join(csv) + "\n"},
               extra={"exact_velocity": [thd(t) for t in times],
                      "velocity_error_bound": bounds})


if __name__ == "__main__":
    main()
