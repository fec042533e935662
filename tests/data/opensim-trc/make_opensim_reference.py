"""OpenSim's own reading of its TRC reader test files (TimeSeriesTableVec3), summarised per
marker: what tests/readers.rs::trc_dialects_read_as_opensim_reads_them compares with.

Usage: python3 make_opensim_reference.py DIR_OF_TRC_FILES  (pip install opensim)
"""
import opensim, json, math, sys, os
d=sys.argv[1]
out={}
for f in sorted(os.listdir(d)):
    try:
        t=opensim.TimeSeriesTableVec3(os.path.join(d,f))
    except Exception as e:
        out[f]={'error':str(e)}; continue
    labels=list(t.getColumnLabels())
    n=t.getNumRows()
    times=list(t.getIndependentColumn())
    keys=list(t.getTableMetaDataKeys())
    rate=float(t.getTableMetaDataAsString('DataRate')) if 'DataRate' in keys else None
    units=t.getTableMetaDataAsString('Units') if 'Units' in keys else None
    cols=[]
    for j,l in enumerate(labels):
        c=t.getDependentColumnAtIndex(j)
        nan=0; s=[0.0,0.0,0.0]; s2=0.0
        for i in range(n):
            v=c[i]
            xs=[v.get(0),v.get(1),v.get(2)]
            if any(math.isnan(x) for x in xs): nan+=1; continue
            for k in range(3): s[k]+=xs[k]
            s2+=sum(x*x for x in xs)
        first=c[0]; last=c[n-1]
        f3=lambda v:[None if math.isnan(v.get(k)) else v.get(k) for k in range(3)]
        cols.append({'label':l,'missing_frames':nan,'sum':s,'sum_sq':s2,'first':f3(first),'last':f3(last)})
    out[f]={'frames':n,'rate_hz':rate,'units':units,'first_time_s':times[0],'last_time_s':times[-1],'markers':cols}
json.dump(out,open('opensim_reference.json','w'),separators=(',',':'))
for k,v in out.items(): print(k, v.get('error') or (v['frames'], len(v['markers']), v['rate_hz'], v['units']))
