# Joint centres of the scaled Gait2354 model along OpenSim's IK of subject01_walk1
# (writes centres.csv; tests/data keeps the hip, knee and ankle columns).
import opensim as osim, numpy as np
import sys
# The folder with subject01_simbody.osim and subject01_walk1_ik.mot (default tests/data/).
d = sys.argv[1] if len(sys.argv) > 1 else 'tests/data/'
m=osim.Model(d+'subject01_simbody.osim')
s=m.initSystem()
ik=osim.TimeSeriesTable(d+'subject01_walk1_ik.mot')
labels=ik.getColumnLabels()
cs=m.getCoordinateSet()
bodies=['pelvis','femur_r','tibia_r','talus_r','calcn_r','toes_r','femur_l','tibia_l','talus_l','calcn_l','toes_l','torso']
out=[]
times=ik.getIndependentColumn()
for i in range(ik.getNumRows()):
    row=ik.getRowAtIndex(i)
    for j,l in enumerate(labels):
        c=cs.get(l)
        v=row[j]
        if c.getMotionType()==1: v=np.deg2rad(v)
        c.setValue(s,v,False)
    m.assemble(s) if False else None
    m.realizePosition(s)
    r=[times[i]]
    for b in bodies:
        p=m.getBodySet().get(b).getPositionInGround(s)
        r+= [p.get(0),p.get(1),p.get(2)]
    com=m.calcMassCenterPosition(s)
    r+=[com.get(0),com.get(1),com.get(2)]
    out.append(r)
hdr='time,'+','.join(f'{b}_{a}' for b in bodies+['com'] for a in 'xyz')
np.savetxt('centres.csv',np.array(out),delimiter=',',header=hdr,comments='')
for b in m.getBodySet():
    print(b.getName(), b.getMass(), b.getMassCenter(), b.getInertia().getMoments())
