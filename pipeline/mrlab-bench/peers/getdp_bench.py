"""`make bench`, chapter 6: mrlab's magnetostatic solver against GetDP on the same non-linear
case (datasets/params/ch6/getdp_nonlinear.toml; peers/ch6/piston.geo + piston.pro with the
same dense B-H tables, through peers/ch6/getdp.py), the same element size in the device and the same element order, in the
same run on this machine. Each code is timed end to end per solve (GetDP: getdp on a mesh that
gmsh wrote beforehand, Newton from zero, post-processing included; mrlab: `mrlab magnetics
solve`, meshing included). Accuracy is the gap field's discretisation error: each run against
its own code's finest solve (second order at 0.1 mm for both, the finest GetDP solves here in
minutes), so neither code is judged by the other's answer; the table also shows every run
against mrlab's reference. "At equal accuracy": for each bound, the
fastest run of each code (its reference run excluded) whose error is within it. Prints JSON
lines and a table. Usage: getdp_bench.py ROOT MRLAB_BIN [current]"""
import json, os, shutil, subprocess, sys, time

root, binary = sys.argv[1], sys.argv[2]
sys.path.insert(0, os.path.join(root, "peers/ch6"))
import getdp as peer  # noqa: E402
current = float(sys.argv[3]) if len(sys.argv) > 3 else 0.4
geometry = os.path.join(root, "datasets/params/ch6/getdp_nonlinear.toml")
# (order, element size in the device [mm]); the last is GetDP's reference. MRLAB_GETDP_CASES
# ("1:0.4,2:0.4") and MRLAB_GETDP_REFERENCE_MM (mrlab's, default 0.1) change them
cases = [(int(o), float(h)) for o, h in (c.split(":") for c in os.environ.get("MRLAB_GETDP_CASES", "1:0.2,1:0.1,2:0.4,2:0.2,2:0.1").split(","))]
ref_h = float(os.environ.get("MRLAB_GETDP_REFERENCE_MM", "0.1"))


def mrlab(order, h):
    t0 = time.perf_counter()
    out = subprocess.run([binary, "--json", "magnetics", "solve", "--geometry", geometry, "--current", str(current), "--h-mm", str(h), "--order", str(order)],
                         check=True, capture_output=True, text=True).stdout
    dt = time.perf_counter() - t0
    r = json.loads(out)["results"][0]
    return {"wall_s": dt, "gap_b_t": r["gap_b_poles_t"], "elements": r["elements"], "newton": r["newton_iterations"]}


have_getdp = shutil.which("getdp") and shutil.which("gmsh")
work = peer.Work() if have_getdp else None
try:
    results = []
    for order, h in cases:
        row = {"order": order, "h_mm": h, "mrlab": mrlab(order, h)}
        if have_getdp:
            row["getdp"] = work.solve(True, order, current, h)
        results.append(row)
    # mrlab's reference: its second-order solve at ref_h (one of the cases, or solved once more)
    ref = next((r["mrlab"] for r in results if (r["order"], r["h_mm"]) == (2, ref_h)), None) or mrlab(2, ref_h)
finally:
    if work:
        work.close()
finest = {"mrlab": ref}
if have_getdp:
    finest["getdp"] = next(r["getdp"] for r in results if (r["order"], r["h_mm"]) == cases[-1])
for r in results:
    for code in finest:
        r[code]["error"] = r[code]["gap_b_t"] / finest[code]["gap_b_t"] - 1.0
        r[code]["error_vs_mrlab_reference"] = r[code]["gap_b_t"] / ref["gap_b_t"] - 1.0
    print(json.dumps({"case": "magnetostatics_vs_getdp", **r}), flush=True)

print(f"references: mrlab order 2 at {ref_h} mm, {ref['elements']} triangles, gap B {ref['gap_b_t']:.6f} T ({ref['wall_s']:.1f} s)"
      + (f"; GetDP order 2 at {cases[-1][1]} mm, gap B {finest['getdp']['gap_b_t']:.6f} T ({100 * (finest['getdp']['gap_b_t'] / ref['gap_b_t'] - 1):+.3f} % from mrlab's)" if have_getdp else ""))
print("error: against the code's own finest solve [against mrlab's reference]")
print(f"{'order':>5} {'h mm':>5} | {'mrlab s':>8} {'tris':>7} {'Newton':>6} {'error %':>16} | {'GetDP s':>8} {'tris':>7} {'Newton':>6} {'error %':>16} | {'speed-up':>8}")
err = lambda c: f"{100 * c['error']:>7.3f} [{100 * c['error_vs_mrlab_reference']:>6.3f}]"
for r in results:
    m, g = r["mrlab"], r.get("getdp")
    gs = f"{g['wall_s']:>8.2f} {g['elements']:>7} {g['newton'] or '-':>6} {err(g):>16}" if g else f"{'(GetDP not installed)':>41}"
    sp = f"{g['wall_s'] / m['wall_s']:>7.1f}x" if g else ""
    print(f"{r['order']:>5} {r['h_mm']:>5} | {m['wall_s']:>8.2f} {m['elements']:>7} {m['newton']:>6} {err(m):>16} | {gs} | {sp}")
summary = {"case": "magnetostatics_equal_accuracy", "reference_gap_b_t": ref["gap_b_t"], "reference_elements": ref["elements"], "current_a": current, "bounds": {},
           "getdp_finest_gap_b_t": finest["getdp"]["gap_b_t"] if have_getdp else None}
if have_getdp:
    for bound in (0.002, 0.001, 0.0005):
        best = {}
        for code in ("mrlab", "getdp"):
            ok = [(r[code]["wall_s"], r["order"], r["h_mm"]) for r in results if abs(r[code]["error"]) <= bound and (r["order"], r["h_mm"]) != cases[-1] and r[code] is not finest[code]]
            best[code] = min(ok) if ok else None
        if best["mrlab"] and best["getdp"]:
            ratio = best["getdp"][0] / best["mrlab"][0]
            print(f"gap field within {100 * bound:.2f} %: mrlab {best['mrlab'][0]:.2f} s (order {best['mrlab'][1]}, {best['mrlab'][2]} mm), "
                  f"GetDP {best['getdp'][0]:.2f} s (order {best['getdp'][1]}, {best['getdp'][2]} mm): mrlab {ratio:.1f}x faster (target 5x)")
            summary["bounds"][str(bound)] = {"mrlab": best["mrlab"], "getdp": best["getdp"], "speedup": ratio}
        else:
            print(f"gap field within {100 * bound:.2f} %: mrlab {best['mrlab']}, GetDP {best['getdp']} (no run of one code reaches it)")
print(json.dumps(summary))
