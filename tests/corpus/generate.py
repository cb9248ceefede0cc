#!/usr/bin/env python3
"""Writes the ingest fixtures under good/ and bad/.

The good files imitate real instrument exports (RheoCompass layouts in English, German and
French, UTF-16LE with BOM and UTF-8, decimal commas, thousands separators, empty trailing
cells, text status columns); the bad files each break one rule. Run from this directory;
the files are committed, this script documents how they were made.
"""
import math, os

def w(path, text, enc="utf-8", bom=False, newline="\n"):
    data = text.replace("\n", newline)
    b = data.encode(enc)
    if bom and enc == "utf-16-le":
        b = b"\xff\xfe" + b
    if bom and enc == "utf-8":
        b = b"\xef\xbb\xbf" + b
    with open(path, "wb") as f:
        f.write(b)

def rc_meta(lang="en"):
    if lang == "en":
        return ("Project:\tMR fluid characterisation\nTest:\tMRD current sweep\nResult:\tCS 25 vol% 0.5 mm\n"
                "Measuring System:\tPP20/MRD/TI/P2-SN41250; [d=20 mm]\nAccessories:\tPS-MRD/70/1T-SN83216\n"
                "Sample:\tS1 CIP 25 vol% silicone oil\nTest Type:\tRotational\nOperator:\tlab\n\n")
    if lang == "de":
        return ("Projekt:\tMRF Charakterisierung\nTest:\tMRD Stromrampe\nErgebnis:\tFK 30 Vol% 0,25 mm\n"
                "Messsystem:\tPP20/MRD/TI/P2-SN41250; [d=20 mm]\nProbe:\tS2 CIP 30 Vol%\n\n")
    return ("Projet:\tCaractérisation MRF\nTest:\tBalayage courant MRD\nÉchantillon:\tS3 CIP 35 vol%\n\n")

EN_HDR = "Interval data:\tPoint No.\tTime\tShear Rate\tShear Stress\tViscosity\tCurrent\tMagnetic Flux Density\tTorque\tNormal Force\tGap\tTemperature\tStatus\n"
EN_UNITS = "\t\t[s]\t[1/s]\t[Pa]\t[Pa·s]\t[A]\t[T]\t[µN·m]\t[N]\t[mm]\t[°C]\t[]\n"

def tau(i):  # a smooth saturating yield-stress curve [Pa]
    return 3200 * math.tanh(1.1 * i) + 25 * i

def en_rows(n, sweep="current", dec=".", group=None, trailing=False):
    rows = []
    for k in range(n):
        if sweep == "current":
            i = 2.0 * k / max(n - 1, 1); rate = 1.0
        else:
            i = 0.5; rate = 10 ** (-1 + 3 * k / max(n - 1, 1))
        t = tau(i) + 0.8 * rate
        vals = [k + 1, 2.0 * (k + 1), rate, t, t / rate, i, 0.24 * i + 0.002, t * 2.0 * math.pi * 0.01 ** 3 / 4 * 1e6 / 1.0, 0.3 + 2.1 * i * i, 0.5, 25.0]
        cells = []
        for j, v in enumerate(vals):
            if j == 0:
                s = str(v)
            else:
                s = f"{v:.6g}" if abs(v) < 1000 or group is None else f"{v:,.3f}"
            if dec == ",":
                s = s.replace(",", "\x00").replace(".", ",").replace("\x00", group or ".")
            elif group == " ":
                s = s.replace(",", " ")
            cells.append(s)
        cells.append("Dy_auto")
        line = "\t" + "\t".join(cells)
        if trailing:
            line += "\t\t"
        rows.append(line)
    return "\n".join(rows) + "\n"

# ---------------------------------------------------------------- good files
w("good/rheocompass_en_utf16.txt",
  rc_meta("en") + "Interval and data points:\t1\t21\n" + EN_HDR + EN_UNITS + en_rows(21, "current", group=",") +
  "\nResult:\tFlow curve 0.5 A\nInterval and data points:\t2\t16\n" + EN_HDR + EN_UNITS + en_rows(16, "rate", group=","),
  enc="utf-16-le", bom=True, newline="\r\n")
DE_HDR = EN_HDR.replace("Interval data:", "Intervalldaten:").replace("Point No.", "Messpunkt").replace("Time", "Zeit").replace("Shear Rate", "Scherrate").replace("Shear Stress", "Schubspannung").replace("Viscosity", "Viskosität").replace("Current", "Strom").replace("Magnetic Flux Density", "Magnetische Flussdichte").replace("Torque", "Drehmoment").replace("Normal Force", "Normalkraft").replace("Gap", "Spalt").replace("Temperature", "Temperatur")
w("good/rheocompass_de_utf8.txt",
  rc_meta("de") + "Intervall und Datenpunkte:\t1\t21\n" + DE_HDR + EN_UNITS + en_rows(21, "current", dec=",", group=".", trailing=True),
  enc="utf-8", bom=True)
FR_HDR = EN_HDR.replace("Interval data:", "Données d'intervalle:").replace("Shear Rate", "Vitesse de cisaillement").replace("Shear Stress", "Contrainte de cisaillement").replace("Viscosity", "Viscosité").replace("Current", "Courant").replace("Magnetic Flux Density", "Induction magnétique").replace("Torque", "Couple").replace("Normal Force", "Force normale").replace("Gap", "Entrefer").replace("Temperature", "Température").replace("Time", "Temps")
w("good/rheocompass_fr_utf16.txt",
  rc_meta("fr") + "Intervalle et points de données:\t1\t11\n" + FR_HDR + EN_UNITS + en_rows(11, "current", dec=",", group=" "),
  enc="utf-16-le", bom=True, newline="\r\n")
w("good/flowcurve_semicolon_decimal_comma.csv",
  "Sample;Current (A);Shear Rate (1/s);Shear Stress (Pa)\n" +
  "".join(f"S1;{c:.2f};{r:.4g};{(tau(c) + 0.9 * r):.2f}\n".replace(".", ",") for c in (0.0, 1.0) for r in [0.1, 1, 10, 100]))

# ---------------------------------------------------------------- bad files
def rc_good_block(n=3):
    return rc_meta("en") + f"Interval and data points:\t1\t{n}\n" + EN_HDR + EN_UNITS + en_rows(n, "current")

bad = {}
bad["empty.csv"] = ""
bad["header_only.csv"] = "Shear Rate (1/s),Shear Stress (Pa)\n"
bad["truncated_last_line.csv"] = "Shear Rate (1/s),Shear Stress (Pa),Current (A)\n1,120.5,0.5\n2,130.1,0.5\n3,14"
bad["wrong_delimiter.csv"] = "Shear Rate (1/s),Shear Stress (Pa),Current (A)\n1,120.5,0.5\n2;130.1;0.5\n"
bad["non_numeric_cell.csv"] = "Shear Rate (1/s),Shear Stress (Pa)\n1,120.5\n2,abc\n"
bad["nan_cell.csv"] = "Shear Rate (1/s),Shear Stress (Pa)\n1,120.5\n2,NaN\n"
bad["inf_cell.csv"] = "Shear Rate (1/s),Shear Stress (Pa)\n1,inf\n"
bad["empty_cell.csv"] = "Shear Rate (1/s),Shear Stress (Pa)\n1,120.5\n2,\n"
bad["unknown_unit.csv"] = "Shear Rate (1/s),Shear Stress (furlong)\n1,120.5\n"
bad["empty_header_field.csv"] = "Shear Rate (1/s),,Shear Stress (Pa)\n1,2,3\n"
bad["non_monotonic_time.csv"] = "Time (s),Force (N)\n0.0,1\n0.1,2\n0.05,3\n"
bad["rc_missing_units_row.txt"] = rc_meta("en") + "Interval and data points:\t1\t2\n" + EN_HDR + en_rows(2, "current")
bad["rc_unknown_unit.txt"] = rc_meta("en") + "Interval and data points:\t1\t2\n" + EN_HDR + EN_UNITS.replace("[Pa]", "[Pascal]") + en_rows(2, "current")
bad["rc_no_header_row.txt"] = rc_meta("en") + "Interval and data points:\t1\t2\n" + EN_UNITS + en_rows(2, "current")
bad["rc_declared_points_mismatch.txt"] = rc_meta("en") + "Interval and data points:\t1\t5\n" + EN_HDR + EN_UNITS + en_rows(3, "current")
bad["rc_mixed_decimal_separators.txt"] = rc_meta("de") + "Intervall und Datenpunkte:\t1\t4\n" + DE_HDR + EN_UNITS + en_rows(3, "current", dec=",") + en_rows(2, "current")[1:].split("\n", 1)[1]
bad["rc_non_numeric_cell.txt"] = rc_good_block().replace("\t0.002\t", "\tn/a\t", 1)
bad["rc_extra_cells.txt"] = rc_good_block().rstrip("\n") + "\t1.5\t2.5\n"
bad["rc_no_data_rows.txt"] = rc_meta("en") + "Interval and data points:\t1\t0\n" + EN_HDR + EN_UNITS
bad["rc_decreasing_time.txt"] = rc_good_block().replace("\t3\t6\t", "\t3\t1\t", 1)
bad["latin1.csv"] = None  # written below as bytes
bad["utf16_without_bom.txt"] = None
bad["binary_garbage.bin"] = None
daq_head = "Header Size:  7\nVersion:  2\nSampling Interval:  0.001\nSampling Rate:  1000\nSample Count:  {n}\nDevice Serial Number:  0\nSample Number, Date/Time, CHANNEL0, CHANNEL1, Events\n"
def daq_rows(n, start=1):
    return "".join(f"{s:>10},   05/13/2022 05:04:23.{(s % 1000):03d} PM, {(-2.9924 + 0.001 * s):.4f}, {0.0443:.4f}\n" for s in range(start, start + n))
bad["daq_duplicated_sample.txt"] = daq_head.format(n=5) + daq_rows(3) + daq_rows(2, start=3)
bad["daq_gap_in_samples.txt"] = daq_head.format(n=5) + daq_rows(3) + daq_rows(2, start=5)
bad["daq_truncated.txt"] = daq_head.format(n=10) + daq_rows(6)
bad["daq_truncated_last_line.txt"] = daq_head.format(n=3) + daq_rows(2) + "         3,   05/13/2022 05:04:23.003 PM, -2.99"
bad["daq_non_numeric_channel.txt"] = daq_head.format(n=3) + daq_rows(1) + "         2,   05/13/2022 05:04:23.002 PM, ERR, 0.0443\n" + daq_rows(1, start=3)
bad["daq_bad_column_header.txt"] = daq_head.format(n=2).replace("Date/Time", "Timestamp") + daq_rows(2)
bad["daq_missing_sampling_interval.txt"] = daq_head.format(n=2).replace("Sampling Interval:  0.001\n", "") .replace("Header Size:  7", "Header Size:  6") + daq_rows(2)
bad["rig_decreasing_time.txt"] = "0.000 1.0 2.0 3.0\n0.001 1.1 2.1 3.1\n0.000 1.2 2.2 3.2\n"
bad["rig_duplicated_time.txt"] = "0.000 1.0 2.0 3.0\n0.001 1.1 2.1 3.1\n0.001 1.2 2.2 3.2\n"
bad["rig_wrong_field_count.txt"] = "0.000 1.0 2.0 3.0\n0.001 1.1 2.1\n"
bad["rig_nan.txt"] = "0.000 1.0 2.0 3.0\n0.001 nan 2.1 3.1\n"
for name, text in bad.items():
    if text is not None:
        w("bad/" + name, text)
with open("bad/latin1.csv", "wb") as f:
    f.write("Shear Rate (1/s),Torque (µN·m)\n1,2\n".encode("latin-1", errors="replace").replace(b"?", b"\xb7"))
with open("bad/utf16_without_bom.txt", "wb") as f:
    f.write("Shear Rate (1/s),Shear Stress (Pa)\n1,2\n".encode("utf-16-le"))
with open("bad/binary_garbage.bin", "wb") as f:
    import random
    r = random.Random(20261212)
    f.write(bytes([0x89, 0x50, 0x4E, 0x47]) + bytes(r.randrange(256) for _ in range(4096)))


# ---- damper-rig records that `mrlab rig analyze` / `mrlab fit damper` must reject (bad_rig/)
def rig_rows(n, dt=0.002, f=1.0, gap_at=None, force=True, extra=None):
    rows = []
    t = 0.0
    for k in range(n):
        if gap_at is not None and k == gap_at:
            t += 0.05
        x = 10 * math.sin(2 * math.pi * f * t)
        v = 10 * 2 * math.pi * f * math.cos(2 * math.pi * f * t)
        cells = [f"{t:.4f}", f"{x:.5f}"]
        if force:
            cells.append(f"{300 * math.tanh(v / 20) + 2 * v:.3f}")
        if extra is not None:
            cells.append(extra)
        rows.append(",".join(cells))
        t += dt
    return "\n".join(rows) + "\n"

os.makedirs("bad_rig", exist_ok=True)
w("bad_rig/no_force_10mm1Hz0x5A.csv", "time (s),displacement (mm)\n" + rig_rows(2000, force=False))
w("bad_rig/gap_10mm1Hz0x5A.csv", "time (s),displacement (mm),force (N)\n" + rig_rows(2000, gap_at=700))
w("bad_rig/short_10mm1Hz0x5A.csv", "time (s),displacement (mm),force (N)\n" + rig_rows(750))
w("bad_rig/no_command_10mm1Hz.csv", "time (s),displacement (mm),force (N)\n" + rig_rows(2000))
w("bad_rig/current_in_volts_10mm1Hz.csv", "time (s),displacement (mm),force (N),current (V)\n" + rig_rows(2000, extra="0.5"))


# ---- a French RheoCompass flow curve of the shape genuine exports have: result "Flow Curve",
# one interval ramping the shear rate down 300 -> 0.006 1/s and one ramping it back up, the
# oscillation columns (frequency, moduli) present but empty, an accumulated strain in %,
# decimal commas, Dy_auto flags, and points the instrument marked '(invalide)' with no values
def fr_flow_curve():
    hdr = ("Données d'intervalle:\tPoint No.\tTemps\tVitesse de cisaillement\tContrainte de cisaillement\tViscosité"
           "\tDéformation de cisaillement\tFréquence\tModule de Stockage\tModule de Perte\tCouple\tStatus\n")
    units = "\t\t[s]\t[1/s]\t[Pa]\t[Pa·s]\t[%]\t[Hz]\t[Pa]\t[Pa]\t[µN·m]\t[]\n"
    n = 15
    rates = [300 * (0.006 / 300) ** (k / (n - 1)) for k in range(n)]
    def fr(v, p=6):
        return f"{v:.{p}g}".replace(".", ",")
    out = ["Projet:\tCaractérisation MRF | PC-LABO, 21/12/2026 | 1\n", "\n",
           "Test:\tCourbe d'écoulement MRF-132DG 0,5 A\n", "\n", "Résultat:\tFlow Curve\n", "\n"]
    strain = 0.0
    t = 0.0
    invalid_at = {1: [6], 2: [3, 11]}
    for interval, seq in ((1, rates), (2, rates[::-1])):
        out.append(f"Intervalle et points de données:\t{interval}\t{n + len(invalid_at[interval])}\n")
        out.append(hdr)
        out.append(units)
        k = 0
        for j in range(n + len(invalid_at[interval])):
            if j in invalid_at[interval]:
                out.append("\t(invalide)" + "\t" * 11 + "\n")
                continue
            rate = seq[k]
            k += 1
            t += 5.0
            strain += rate * 5.0 * 100.0
            tau = 1250.0 + 0.9 * rate  # a Bingham MR fluid: tau_y 1250 Pa, eta_p 0.9 Pa s
            cells = [str(j + 1), fr(t, 5), fr(rate, 5), fr(tau, 6), fr(tau / rate, 6), fr(strain, 5), "", "", "",
                     fr(tau * math.pi * 0.01 ** 3 / 2 * 1e6, 6), "Dy_auto"]
            out.append("\t" + "\t".join(cells) + "\n")
        out.append("\n")
    w("good/rheocompass_fr_flowcurve_utf16.txt", "".join(out), enc="utf-16-le", bom=True, newline="\r\n")


fr_flow_curve()
