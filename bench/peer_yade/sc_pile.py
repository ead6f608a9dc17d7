# SC-Al clump pile in Yade (run with: yade -j1 -n -x sc_pile.py), the Yade half of
# bench/peer_yade/run.sh. 845 spherical-cone seeds (rigid clumps of 3 spheres) are poured into an
# aluminium facet cylinder (ID 54 mm) standing on an aluminium plate, settled, the cylinder is
# lifted at 20 mm/s until its lower rim clears the pile, and the run goes on until every clump is
# slower than 5 mm/s for 0.1 s (after the rim has cleared), or 8 s simulated.
#
# (facetCylinder: the default orientation already gives a cylinder along +z.)
# Contact law: Ip2_FrictMat_FrictMat_MindlinPhys + Law2_ScGeom_MindlinPhys_Mindlin (Hertz normal,
# Mindlin tangential with history, Tsuji/EDEM normal damping from the restitution, Coulomb cap),
# with includeMoment: an elastic-plastic rolling spring (kr constant) capped at eta*Rmean*Fn.
#
# Environment (all optional):
#   SC_OUT       output folder (yade.dump, yade_result.json)        default bench/out/yade/yade_sc
#   SC_TEMPLATE  spherical_cone.vtu written by `demcal shapes`        default /tmp/shp/spherical_cone.vtu
#   SC_DT        time step [s]; 0 = 0.2 * Rayleigh time of the smallest sub-sphere   default 0
#   SC_N         number of seeds                                      default 845
#   SC_MAX_S     simulated-time limit [s]                             default 8
#   SC_SEED      random seed                                          default 1
import json, math, os, re, sys, time
import numpy as np
from yade import geom, utils
from yade.wrapper import *  # noqa: F401,F403 (Yade classes)

OUT = os.environ.get('SC_OUT', 'bench/out/yade/yade_sc')
TEMPLATE = os.environ.get('SC_TEMPLATE', '/tmp/shp/spherical_cone.vtu')
DT = float(os.environ.get('SC_DT', '0'))
N = int(os.environ.get('SC_N', '845'))
MAX_S = float(os.environ.get('SC_MAX_S', '8'))
SEED = int(os.environ.get('SC_SEED', '1'))
os.makedirs(OUT, exist_ok=True)
rng = np.random.default_rng(SEED)

# ---------------------------------------------------------------- materials (G/100 seeds)
G_SEED, NU_SEED, RHO_SEED = 1.37e8 * 0.01, 0.4, 1180.0
G_AL, NU_AL, RHO_AL = 2.5e10, 0.34, 2700.0
E_SEED = 2 * G_SEED * (1 + NU_SEED)
E_AL = 2 * G_AL * (1 + NU_AL)
MU_SS, MU_SW = 0.2, 0.342          # static friction seed-seed, seed-wall
E_SS, E_SW = 0.37, 0.729           # restitution
MUR_SS, MUR_SW = 0.062, 0.052      # rolling friction
R_CYL, H_CYL, V_LIFT = 0.027, 0.300, 0.020
VOL_STD, FILL = 0.15, 0.25
SETTLE_MIN, SETTLE_MAX, SETTLE_V = 0.2, 1.0, 0.020   # as demcal's defaults
REST_V, REST_WIN = 0.005, 0.1

seedMat = O.materials.append(FrictMat(young=E_SEED, poisson=NU_SEED, density=RHO_SEED,
                                      frictionAngle=math.atan(MU_SS), label='maize'))
alMat = O.materials.append(FrictMat(young=E_AL, poisson=NU_AL, density=RHO_AL,
                                    frictionAngle=math.atan(MU_SW), label='aluminium'))

# ---------------------------------------------------------------- clump template
txt = open(TEMPLATE).read()
def vtk_array(name):
    m = re.search(r'Name="%s"[^>]*>(.*?)</DataArray>' % name, txt, re.S)
    return np.array(m.group(1).split(), float)
tr = vtk_array('radius')
tc = vtk_array('Points').reshape(-1, 3)

def rand_rot():
    # uniform random rotation matrix (Shoemake)
    u1, u2, u3 = rng.random(3)
    q = np.array([math.sqrt(1 - u1) * math.sin(2 * math.pi * u2), math.sqrt(1 - u1) * math.cos(2 * math.pi * u2),
                  math.sqrt(u1) * math.sin(2 * math.pi * u3), math.sqrt(u1) * math.cos(2 * math.pi * u3)])
    x, y, z, w = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])

# sizes: volume ~ N(V0, 0.15 V0) truncated at +-3 std, template scaled by (V/V0)^(1/3)
vr = []
while len(vr) < N:
    v = rng.normal(1.0, VOL_STD)
    if abs(v - 1.0) <= 3 * VOL_STD:
        vr.append(v)
scales = np.array(vr) ** (1.0 / 3.0)

# ---------------------------------------------------------------- random sequential addition
area = math.pi * R_CYL ** 2
vol_total = float(np.sum(scales ** 3)) * 268.35e-9  # sub-sphere union volume of the template (demcal shapes)
col_h = vol_total / (FILL * area)
z0 = 0.0
placed_c = np.zeros((0, 3))
placed_r = np.zeros(0)
clumps = []
for i in range(N):
    s = scales[i]
    r = tr * s
    for attempt in range(200000):
        Rm = rand_rot()
        c = (tc * s) @ Rm.T
        reach = np.max(np.hypot(c[:, 0], c[:, 1]) + r)
        rho = (R_CYL - reach - 1e-5) * math.sqrt(rng.random())
        phi = 2 * math.pi * rng.random()
        zmin = -np.min(c[:, 2] - r) + 1e-4
        zc = z0 + zmin + rng.random() * max(col_h - 2 * zmin, 1e-3)
        p = np.array([rho * math.cos(phi), rho * math.sin(phi), zc])
        cc = c + p
        if placed_r.size:
            d = np.linalg.norm(placed_c[None, :, :] - cc[:, None, :], axis=2)
            if np.any(d < placed_r[None, :] + r[:, None]):
                if attempt % 2000 == 1999:
                    col_h *= 1.02   # grow the column if it is too crowded
                continue
        break
    placed_c = np.vstack([placed_c, cc])
    placed_r = np.concatenate([placed_r, r])
    clumps.append((cc, r))

# ---------------------------------------------------------------- walls
plate = O.bodies.append(utils.wall((0, 0, 0), axis=2, sense=0, material=alMat))
N_SEG = 64  # polygon circumscribed about the 54 mm circle: its flat faces lie at R_CYL
cyl = O.bodies.append(geom.facetCylinder(center=(0, 0, H_CYL / 2), radius=R_CYL / math.cos(math.pi / N_SEG), height=H_CYL,
                                         segmentsNumber=N_SEG, wallMask=4, material=alMat, fixed=True))
wall_ids = [plate] + list(cyl)
for w in wall_ids:
    # the Mindlin damping uses m1*m2/(m1+m2) when neither body is dynamic (clump members are not):
    # a heavy wall makes that the seed's own mass
    O.bodies[w].state.mass = 1e6

# ---------------------------------------------------------------- seeds
clump_ids, member_ids = [], []
for cc, r in clumps:
    sph = [utils.sphere(tuple(cc[k]), float(r[k]), material=seedMat) for k in range(len(r))]
    cid, mids = O.bodies.appendClumped(sph, discretization=40)
    clump_ids.append(cid)
    member_ids.append(list(mids))
# damping mass: Yade takes the members' own sphere masses; give each member its clump's mass so the
# damping uses the body masses (as demcal does). Member masses are not used for the motion.
for cid, mids in zip(clump_ids, member_ids):
    m = O.bodies[cid].state.mass
    for k in mids:
        O.bodies[k].state.mass = m
n_sub = sum(len(m) for m in member_ids)
r_min = float(min(O.bodies[k].shape.radius for m in member_ids for k in m))

# ---------------------------------------------------------------- time step
T_R = math.pi * r_min * math.sqrt(RHO_SEED / G_SEED) / (0.1631 * NU_SEED + 0.8766)
dt = DT if DT > 0 else 0.2 * T_R

# ---------------------------------------------------------------- engines
ETA = MUR_SS
# rolling stiffness (Ai et al. 2011, k_r = 2.25 k_n mu_r^2 R^2) at a typical pile contact:
# F_n = 0.01 N between two R = 3 mm sub-spheres -> k_n ~ 780 N/m, R_r = 3 mm
def hertz_kn(F, R, Estar):
    kno = 4.0 / 3.0 * Estar * math.sqrt(R)
    d = (F / kno) ** (2.0 / 3.0)
    return 1.5 * kno * math.sqrt(d)
ESTAR_SS = E_SEED / (2 * (1 - NU_SEED ** 2))
KROT = 2.25 * hertz_kn(0.01, 1.5e-3, ESTAR_SS) * MUR_SS ** 2 * 3e-3 ** 2

ip2 = Ip2_FrictMat_FrictMat_MindlinPhys(
    en=MatchMaker(matches=((seedMat, seedMat, E_SS), (seedMat, alMat, E_SW))),
    es=MatchMaker(matches=((seedMat, seedMat, E_SS), (seedMat, alMat, E_SW))),
    frictAngle=MatchMaker(matches=((seedMat, seedMat, math.atan(MU_SS)), (seedMat, alMat, math.atan(MU_SW)))),
    krot=KROT, ktwist=0, eta=ETA)
law = Law2_ScGeom_MindlinPhys_Mindlin(includeMoment=True, label='law')
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Facet_Aabb(), Bo1_Wall_Aabb()], verletDist=0.5 * r_min),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Facet_Sphere_ScGeom(), Ig2_Wall_Sphere_ScGeom()],
                    [ip2], [law]),
    NewtonIntegrator(damping=0.0, gravity=(0, 0, -9.81), label='newton'),
    TranslationEngine(ids=list(cyl), translationAxis=(0, 0, 1), velocity=V_LIFT, dead=True, label='lift'),
    PyRunner(iterPeriod=50, command='control()', label='ctl'),
]
O.dt = dt
member_set = set(k for m in member_ids for k in m)

def fix_wall_rolling():
    # eta is one value per Ip2 functor: set seed-wall contacts to their own rolling friction
    for w in wall_ids:
        for i in O.bodies[w].intrs():
            if not i.isReal:
                continue
            s = i.id2 if i.id1 == w else i.id1
            i.phys.maxBendPl = MUR_SW * O.bodies[s].shape.radius

def max_speed():
    return max(O.bodies[c].state.vel.norm() for c in clump_ids)

def top():
    return max(O.bodies[k].state.pos[2] + O.bodies[k].shape.radius for k in member_set)

phase = {'name': 'settle', 't_settle': None, 't_clear': None, 'rest_since': None, 'end': None}
d_mean = 2 * (float(np.mean(scales ** 3)) * np.sum(tr ** 3)) ** (1.0 / 3.0)

def control():
    fix_wall_rolling()
    t = O.time
    v = max_speed()
    if phase['name'] == 'settle':
        if (t >= SETTLE_MIN and v < SETTLE_V) or t >= SETTLE_MAX:
            phase['name'] = 'lift'
            phase['t_settle'] = t
            lift.dead = False
    elif phase['name'] == 'lift':
        if cyl_bottom() > top() + d_mean:
            phase['name'] = 'rest'
            phase['t_clear'] = t
            lift.dead = True
            for f in cyl:
                O.bodies[f].state.vel = (0, 0, 0)
    elif phase['name'] == 'rest':
        if v < REST_V:
            if phase['rest_since'] is None:
                phase['rest_since'] = t
            elif t - phase['rest_since'] >= REST_WIN:
                phase['end'] = 'rest'
                O.pause()
        else:
            phase['rest_since'] = None
    if t >= MAX_S and phase['end'] is None:
        phase['end'] = 'time_limit'
        O.pause()

z_fac0 = min(min(O.bodies[f].shape.vertices[k][2] + O.bodies[f].state.pos[2] for k in range(3)) for f in cyl)
pos0 = O.bodies[cyl[0]].state.pos[2]
def cyl_bottom():
    return z_fac0 + (O.bodies[cyl[0]].state.pos[2] - pos0)

print('member dynamic: %s, member mass %.4g kg, clump mass %.4g kg' % (O.bodies[member_ids[0][0]].dynamic, O.bodies[member_ids[0][0]].state.mass, O.bodies[clump_ids[0]].state.mass), file=sys.stderr)
print('yade: %d clumps, %d sub-spheres, r_min %.6g m, T_R %.6g s, dt %.6g s (%.4f T_R), PWaveTimeStep %.6g s, krot %.4g N m/rad'
      % (len(clump_ids), n_sub, r_min, T_R, dt, dt / T_R, utils.PWaveTimeStep(), KROT), file=sys.stderr)
sys.stderr.flush()
t0 = time.time()
O.run()
O.wait()
wall = time.time() - t0
steps = O.iter

# ---------------------------------------------------------------- output
with open(os.path.join(OUT, 'yade.dump'), 'w') as f:
    f.write('ITEM: TIMESTEP\n%d\nITEM: NUMBER OF ATOMS\n%d\n' % (steps, n_sub))
    f.write('ITEM: BOX BOUNDS ff ff ff\n-0.5 0.5\n-0.5 0.5\n-0.1 0.5\n')
    f.write('ITEM: ATOMS id mol radius x y z\n')
    n = 0
    for j, mids in enumerate(member_ids):
        for k in mids:
            b = O.bodies[k]
            n += 1
            f.write('%d %d %.9g %.9g %.9g %.9g\n' % (n, j + 1, b.shape.radius, b.state.pos[0], b.state.pos[1], b.state.pos[2]))
res = {'engine': 'yade', 'n_clumps': len(clump_ids), 'n_sub_spheres': n_sub, 'dt_s': dt, 'dt_over_T_R': dt / T_R,
       'rayleigh_time_s': T_R, 'pwave_dt_s': utils.PWaveTimeStep(), 'krot_Nm_rad': KROT, 'steps': steps,
       'simulated_s': O.time, 'wall_s': wall, 'sub_sphere_steps_per_s': n_sub * steps / wall,
       't_settle_s': phase['t_settle'], 't_clear_s': phase['t_clear'], 'end': phase['end'],
       'v_max_end_mm_s': max_speed() * 1e3}
json.dump(res, open(os.path.join(OUT, 'yade_result.json'), 'w'), indent=1)
print(json.dumps(res), file=sys.stderr)
sys.exit(0)
