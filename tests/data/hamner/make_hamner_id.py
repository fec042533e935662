"""Makes hamner/subject02_running_id.sto, OpenSim's inverse dynamics of Hamner's treadmill run, and
hamner/subject02_registered_no_forces.osim, the scaled model it used without its muscles.

Run from the repository's root with `pip install opensim` (4.6) and ../shared/data beside the
clone: python3 tests/data/hamner/make_hamner_id.py. Works in a temporary folder (OpenSim writes
opensim.log and its models there), copies the result here.

1. The generic Hamner 2010 model scaled and marker-placed by the example's own Setup_Scale.xml
   (static trial, 65.9 kg).
2. Inverse dynamics on the example's IK result (subject02_running_ik.mot) with its
   External_Loads.xml, the coordinates low-passed at 12 Hz (locoproof's running cut-off), muscles
   excluded, over the IK's whole time range.
"""
import os
import shutil
import tempfile

import opensim as osim

here = os.path.dirname(os.path.abspath(__file__))
shared = os.path.join(here, "..", "..", "..", "..", "shared", "data")
work = tempfile.mkdtemp()
for f in ["Setup_Scale.xml", "subject02_static.trc", "subject02_running_ik.mot",
          "subject02_running_grf.mot", "External_Loads.xml"]:
    shutil.copy(os.path.join(shared, "opensim-hamner-run", f), work)
shutil.copy(os.path.join(shared, "opensim-models-generic", "FullBodyModel_Hamner2010_v2_0.osim"), work)
os.chdir(work)

st = osim.ScaleTool("Setup_Scale.xml")
st.getGenericModelMaker().setModelFileName("FullBodyModel_Hamner2010_v2_0.osim")
st.getModelScaler().setOutputModelFileName("subject02_scaled.osim")
st.getMarkerPlacer().setOutputModelFileName("subject02_registered.osim")
st.setPathToSubject("")
assert st.run()

idt = osim.InverseDynamicsTool()
idt.setModel(osim.Model("subject02_registered.osim"))
idt.setCoordinatesFileName("subject02_running_ik.mot")
idt.setExternalLoadsFileName("External_Loads.xml")
idt.setLowpassCutoffFrequency(12.0)
ik = osim.Storage("subject02_running_ik.mot")
idt.setStartTime(ik.getFirstTime())
idt.setEndTime(ik.getLastTime())
idt.setResultsDir(".")
idt.setOutputGenForceFileName("subject02_running_id.sto")
excluded = osim.ArrayStr()
excluded.append("Muscles")
idt.setExcludedForces(excluded)
assert idt.run()
shutil.copy("subject02_running_id.sto", os.path.join(here, "subject02_running_id.sto"))
model = open("subject02_registered.osim").read()
a = model.index('\t\t<ForceSet name="forceset">')
b = model.index("</ForceSet>") + len("</ForceSet>")
comment = "\t\t<!-- ForceSet (muscles) removed for locoproof's tests; see tests/data/README.md -->"
with open(os.path.join(here, "subject02_registered_no_forces.osim"), "w") as f:
    f.write(model[:a] + comment + model[b:])
print("wrote", here)
