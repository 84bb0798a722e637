#!/usr/bin/env python3
# Each landmark's direction error against a simulated recording's truth: the landmark's ray
# at its capture (capture R_VW times direction_c0) taken back to C0 with the true R_VW of
# that moment. A landmark registered off pins every frame that sees only it to its error.
#
#   scripts/landmark-truth.py SITE.json RECORDING_DIR      (RECORDING_DIR/truth.csv)
import json, math, sys, bisect
site = json.load(open(sys.argv[1])); rows = []
for line in open(sys.argv[2] + '/truth.csv').read().split('\n')[1:]:
    if line.strip(): v = line.split(','); rows.append((int(v[0]), [float(x) for x in v[1:]]))
ts = [r[0] for r in rows]
def mat(q):
    w,x,y,z = q; n = math.sqrt(w*w+x*x+y*y+z*z); w,x,y,z = w/n,x/n,y/n,z/n
    return [[1-2*(y*y+z*z), 2*(x*y-w*z), 2*(x*z+w*y)],[2*(x*y+w*z), 1-2*(x*x+z*z), 2*(y*z-w*x)],[2*(x*z-w*y), 2*(y*z+w*x), 1-2*(x*x+y*y)]]
def truth(t):
    i = bisect.bisect_left(ts, t); i = min(max(i,1), len(ts)-1)
    t0,q0 = rows[i-1]; t1,q1 = rows[i]; a = (t-t0)/(t1-t0) if t1>t0 else 0
    if sum(p*q for p,q in zip(q0,q1)) < 0: q1 = [-x for x in q1]
    return mat([p*(1-a)+q*a for p,q in zip(q0,q1)])
mv = lambda M,v: [sum(M[r][c]*v[c] for c in range(3)) for r in range(3)]
mtv = lambda M,v: [sum(M[c][r]*v[c] for c in range(3)) for r in range(3)]
azel = lambda d: (math.degrees(math.atan2(-d[0], -d[2])), math.degrees(math.asin(max(-1,min(1,d[1])))))
errs = []
for lm in site['landmarks']:
    d = lm['direction_c0']; n = math.sqrt(sum(x*x for x in d)); d = [x/n for x in d]
    cap = lm['capture']; ray = mv(mat(cap['R_VW']), d); dt = mtv(truth(cap['t_ns']), ray)
    e = math.degrees(math.acos(max(-1,min(1,sum(p*q for p,q in zip(d,dt))))))
    a,el = azel(d); a2,el2 = azel(dt); errs.append(e)
    print('%3d t=%6.1fs az %8.2f el %6.2f  err %.3f deg (daz %+.3f del %+.3f)' % (lm['id'], cap['t_ns']*1e-9, a, el, e, a-a2, el-el2))
errs.sort(); print('median %.3f max %.3f deg' % (errs[len(errs)//2], errs[-1]))
