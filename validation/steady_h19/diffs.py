import sys, subprocess
# usage: diffs.py A B (timeseries.csv each) -> per column diff in combined SE
st = "/work/main/build/lfdem_steady"
out = subprocess.run([st, "--discard", "1", "--columns=eta_r,N2,pressure,contacts_per_particle", "--", sys.argv[1], sys.argv[2]],
                     capture_output=True, text=True, check=True).stdout
rows = {}
for line in out.splitlines()[1:]:
    f = line.split()
    rows[(f[0], f[1])] = (float(f[3]), float(f[4]))
for col in ("eta_r", "N2", "pressure", "contacts_per_particle"):
    (mo, so), (mn, sn) = rows[(sys.argv[1], col)], rows[(sys.argv[2], col)]
    se = (so*so + sn*sn) ** 0.5
    print(f"  {col:24s} {mo:9.4g} +- {so:7.3g}  vs {mn:9.4g} +- {sn:7.3g}  diff {mn-mo:+9.3g} = {(mn-mo)/se:+.2f} combined SE")
