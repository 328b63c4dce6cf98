#!/usr/bin/python3
"""Why Debian's driftFluxFoam (OpenFOAM v1912) diverges on drycoat's meshes: minimal cases,
each run for a few dozen time steps, the largest Courant number per step recorded.

  1 interFoam damBreak, the shipped tutorial as it is (orthogonal hexes)
  2 the same tutorial with its mesh sheared by 14 degrees (x += 0.25 y: every cell 14 deg
    non-orthogonal, checkMesh OK), nothing else changed
  3 driftFluxFoam, a closed box with a moving lid (orthogonal hexes, blockMesh), pure carrier
    (alpha = 0), g = 0, laminar: the flow the lid drives must develop smoothly
  4 the same with the box's top and bottom made a skewed quadrilateral (0,0) (1,0) (1.25,1)
    (0.3,0.85) (x 0.1 m; skewed hexes, 28 deg non-orthogonal at most, checkMesh OK)
  5 pimpleFoam on the sheared box of 4 (the same lid, fluid and schemes)
  7, 8 buoyantBoussinesqPimpleFoam (single phase: no MULES, no volume fraction; g = 0,
    uniform T) on the box of 3 and on the sheared box of 4: like interFoam and driftFluxFoam
    (and unlike pimpleFoam) it sets the cell velocity from the face fluxes,
    U = HbyA + rAU fvc::reconstruct((phig - p_rghEqn.flux())/rAUf)

Measured here (2026-12-17, the project's VM; the largest Courant numbers as the logs print
them, one line per step after the solver's initial one): 1 stable (0, 0, 0.107, 0.057,
0.054), 2 diverges (0, 0, 0.128, 6.6e6, 5.2e22, then a floating-point exception), 3 stable
(2.1e-6 ... 1e-5), 4 diverges (7.8e-5, 1.99, 1.3e9, 1.1e19), 5 stable (0, 2.5e-6 ... 1e-5).
Also measured by hand with the same dictionaries (drycoat's coarse hybridizer mesh,
56 544 tets; a gmsh tet box; its polyDualMesh; extruded-triangle prisms): driftFluxFoam
diverges on every non-orthogonal mesh within 1-9 steps -- pure carrier or sludge/water,
g = 0 or not, MRF on or off, laminar or k-epsilon, fixedFluxPressure or zeroGradient
p_rgh, corrected / limited 0.33 / uncorrected laplacian with 0-2 non-orthogonal
correctors, with or without momentum predictor, upwind or linearUpwind, dt from 1e-6 to
1e-2 s, nu up to 1e-2 m2/s; at rest it stays at rest. Cases 7 / 8 (measured 2026-12-17):
stable on the orthogonal box (Co 2.1e-6 ... 1.2e-5), diverging on the sheared one with
the same Courant numbers as driftFluxFoam there (7.7e-5, 1.96, 1.2e9, 1.1e19): the
defect is in the pressure-velocity algorithm these solvers share, not in any multiphase
part. twoPhaseEulerFoam's own mixerVessel2D tutorial (by hand) also stops at its first
step with a floating-point exception. pimpleFoam is stable on the
hybridizer mesh with the limited laplacian and 2 correctors (it diverges there with
corrected and none). So the divergence is not the air/particle density ratio, nor the
MRF zone, nor the closed loop, nor the blades: it is these p_rgh solvers (interFoam and
driftFluxFoam reconstruct the cell velocity from the face fluxes, pimpleFoam does not)
on meshes whose cells are widely non-orthogonal or skewed, in this build; case 6, whose
cells are orthogonal but at its refinement interfaces (25.5 deg at most, 8.5 mean), runs.
We cannot rebuild the solvers (no
headers ship). Route: a castellated (Cartesian, staircase) hex mesh of the chamber (case 6), or
another shipped solver (docs: openfoam-cases/MIXTURE.md).

  6 (with --chamber MESH_DIR, the folder of meshes/hybridizer.py) the route: drycoat's
    chamber + pipe walls (the Gmsh model's STL) meshed by snappyHexMesh's castellated stage
    only (hexes, no snapping; cells of 4 mm, one refinement level at the walls), the MRF
    zone a cylinder cell zone; driftFluxFoam with the MRF zone at 5000 rpm, 1 % silicon
    particles (2330 kg/m3), g = -9.81 y, the Stokes settling velocity of 20 um particles,
    laminar, dt = 20 us. Measured: 97 443 cells (91 084 hexes), non-orthogonality 25.5 deg
    at most (refinement interfaces), 100 steps stable (Co 1.3-2.3), alpha within
    0.0099964-0.0100037 and its volume mean 0.01 (2 min 50 s for all six cases, machine loaded).

Usage: drift_probe.py --out DIR [--steps 30] [--chamber MESH_DIR [--chamber-steps 100]]
Prints one line per case and writes DIR/probe.json.
"""
import argparse
import glob
import gzip
import os
import re
import shutil
import subprocess
import sys

from drycoat.constants import GRAVITY
from drycoat.fileio import atomic_open, read_json, read_text, run_stage, write_json_atomic, write_text_atomic
import castellated  # noqa: E402  (the castellated mesh's dictionaries)

EXAMPLES = "/usr/share/doc/openfoam-examples/examples"
DAMBREAK = os.path.join(EXAMPLES, "multiphase/interFoam/laminar/damBreak/damBreak")
ENV = dict(os.environ, WM_PROJECT_DIR="/usr/share/openfoam")
HEADER = "FoamFile {{ version 2.0; format ascii; class {cls}; object {obj}; }}\n"


def copy_tutorial(src, dst):
    shutil.copytree(src, dst)
    for gz in glob.glob(os.path.join(dst, "**", "*.gz"), recursive=True):
        with gzip.open(gz, "rt") as f:
            text = f.read()
        with atomic_open(gz[:-3]) as f:
            f.write(text)
        os.remove(gz)


def run(case, *args, log):
    r = subprocess.run(list(args), cwd=case, env=ENV, capture_output=True, text=True, timeout=1800)
    with atomic_open(os.path.join(case, f"log.{log}")) as f:
        f.write(r.stdout + r.stderr)
    return r


def courant(case, app):
    text = read_text(os.path.join(case, f"log.{app}"), errors="replace")
    return [float(m) for m in re.findall(r"^Courant Number mean: \S+ max: (\S+)", text, re.M)]


def shear_block_vertices(path, k):
    """x += k y for every vertex of a blockMeshDict's vertices list."""
    s = read_text(path)
    i = s.index("vertices")
    j = s.index(");", i)

    def one(m):
        x, y, z = map(float, m.group(1).split())
        return f"({x + k * y:.9g} {y:.9g} {z:.9g})"
    s = s[:i] + re.sub(r"\(\s*([-0-9.eE+]+\s+[-0-9.eE+]+\s+[-0-9.eE+]+)\s*\)", one, s[i:j]) + s[j:]
    write_text_atomic(path, s)


def non_orthogonality(case):
    r = run(case, "checkMesh", log="checkMesh")
    m = re.search(r"Mesh non-orthogonality Max: (\S+)", r.stdout)
    return float(m.group(1)) if m else None, "Mesh OK." in r.stdout


def dambreak(out, sheared, steps):
    case = os.path.join(out, "damBreak" + ("-sheared" if sheared else ""))
    copy_tutorial(DAMBREAK, case)
    if sheared:
        shear_block_vertices(os.path.join(case, "system/blockMeshDict"), 0.25)
    shutil.copy(os.path.join(case, "0/alpha.water.orig"), os.path.join(case, "0/alpha.water"))
    run(case, "blockMesh", log="blockMesh")
    nonorth, ok = non_orthogonality(case)
    run(case, "setFields", log="setFields")
    cd = os.path.join(case, "system/controlDict")    # a few dozen steps are enough
    text = re.sub(r"^endTime .*;", "endTime 0.05;", read_text(cd), flags=re.M)
    with atomic_open(cd) as f:
        f.write(text)
    return case, nonorth, ok, "interFoam"


def drift_flux_fields(w, alpha, g_y, v0_y):
    """The driftFluxFoam dictionaries both probe cases share: p_rgh (fixedFluxPressure) and a
    uniform particle fraction alpha on every wall, gravity g_y along y, laminar, silicon in
    air (slurry mixture viscosity) settling at v0_y along y (relative-velocity model simple,
    no hindering: a = 0). w(rel, class, body) writes one file of the case."""
    w("0/p_rgh", "volScalarField", "dimensions [1 -1 -2 0 0 0 0]; internalField uniform 0;\n"
      "boundaryField { \".*\" { type fixedFluxPressure; value uniform 0; } }")
    w("0/alpha.particles", "volScalarField", f"dimensions [0 0 0 0 0 0 0]; internalField uniform {alpha:g};\n"
      "boundaryField { \".*\" { type zeroGradient; } }")
    w("constant/g", "uniformDimensionedVectorField", f"dimensions [0 1 -2 0 0 0 0]; value (0 {g_y:g} 0);")
    w("constant/turbulenceProperties", "dictionary", "simulationType laminar;")
    w("constant/transportProperties", "dictionary", f"""phases (particles air);
particles {{ transportModel slurry; rho 2330; }}
air {{ transportModel Newtonian; nu 1.5e-05; rho 1.2; }}
relativeVelocityModel simple;
"(simple|general)Coeffs" {{ V0 (0 {v0_y:.6g} 0); a 0; a1 0.1; residualAlpha 0; }}""")


def lid_box(out, app, skew, steps):
    """A closed 10 x 10 x 4 cm box, 20 x 20 x 8 hexes, the top wall moving at 0.01 m/s in x,
    the rest no-slip; air; driftFluxFoam (pure carrier, alpha = 0, g = 0, laminar) or
    pimpleFoam; dt = 1 ms."""
    case = os.path.join(out, f"lid-{app}" + ("-sheared" if skew else ""))
    for d in ("0", "constant", "system"):
        os.makedirs(os.path.join(case, d))
    w = lambda rel, cls, body: write_text_atomic(os.path.join(case, rel),  # noqa: E731
        HEADER.format(cls=cls, obj=os.path.basename(rel)) + body + "\n")
    x2, x3 = (1.25, 0.3) if skew else (1.0, 0.0)
    y3 = 0.85 if skew else 1.0
    w("system/blockMeshDict", "dictionary", f"""convertToMeters 0.1;
vertices ( (0 0 0) (1 0 0) ({x2} 1 0) ({x3} {y3} 0) (0 0 0.4) (1 0 0.4) ({x2} 1 0.4) ({x3} {y3} 0.4) );
blocks ( hex (0 1 2 3 4 5 6 7) (20 20 8) simpleGrading (1 1 1) );
boundary ( walls {{ type wall; faces ( (0 3 2 1) (0 4 7 3) (1 2 6 5) (0 1 5 4) (3 7 6 2) ); }}
           lid {{ type wall; faces ( (4 5 6 7) ); }} );""")
    w("system/controlDict", "dictionary", f"""application {app}; startFrom startTime; startTime 0; stopAt endTime;
endTime {steps * 1e-3:g}; deltaT 1e-3; writeControl timeStep; writeInterval 100000; purgeWrite 0;
writeFormat ascii; writePrecision 6; writeCompression off; timeFormat general; timePrecision 6;
runTimeModifiable no; adjustTimeStep no; maxCo 1; maxAlphaCo 1; maxDeltaT 1;""")
    w("0/U", "volVectorField", "dimensions [0 1 -1 0 0 0 0]; internalField uniform (0 0 0);\n"
      "boundaryField { walls { type noSlip; } lid { type fixedValue; value uniform (0.01 0 0); } }")
    lap = "laplacianSchemes { default Gauss linear limited corrected 0.33; }\n" \
          "snGradSchemes { default limited corrected 0.33; }\ninterpolationSchemes { default linear; }\n" \
          "ddtSchemes { default Euler; }\ngradSchemes { default Gauss linear; }\n"
    # the same pressure-velocity loop for every solver compared on the box
    pimple = "PIMPLE { momentumPredictor no; nCorrectors 3; nNonOrthogonalCorrectors 2; pRefCell 0; pRefValue 0; }"
    if app == "buoyantBoussinesqPimpleFoam":
        # single phase, no MULES, no alpha: but, like interFoam and driftFluxFoam, it sets the
        # cell velocity from the face fluxes (U = HbyA + rAU fvc::reconstruct(...)), where
        # pimpleFoam takes U = HbyA - rAU grad(p)
        w("0/p_rgh", "volScalarField", "dimensions [0 2 -2 0 0 0 0]; internalField uniform 0;\n"
          "boundaryField { \".*\" { type fixedFluxPressure; value uniform 0; } }")
        w("0/p", "volScalarField", "dimensions [0 2 -2 0 0 0 0]; internalField uniform 0;\n"
          "boundaryField { \".*\" { type calculated; value uniform 0; } }")
        w("0/T", "volScalarField", "dimensions [0 0 0 1 0 0 0]; internalField uniform 300;\n"
          "boundaryField { \".*\" { type zeroGradient; } }")
        w("0/alphat", "volScalarField", "dimensions [0 2 -1 0 0 0 0]; internalField uniform 0;\n"
          "boundaryField { \".*\" { type calculated; value uniform 0; } }")
        w("constant/g", "uniformDimensionedVectorField", "dimensions [0 1 -2 0 0 0 0]; value (0 0 0);")
        w("constant/transportProperties", "dictionary",
          "transportModel Newtonian; nu 1.5e-05; beta 3e-03; TRef 300; Pr 0.7; Prt 0.85;")
        w("constant/turbulenceProperties", "dictionary", "simulationType laminar;")
        w("system/fvSchemes", "dictionary", lap + "divSchemes { default none; div(phi,U) Gauss linearUpwind grad(U); "
          "div(phi,T) Gauss upwind; div((nuEff*dev2(T(grad(U))))) Gauss linear; }")
        w("system/fvSolution", "dictionary", "solvers { p_rgh { solver GAMG; smoother GaussSeidel; tolerance 1e-6; "
          "relTol 0.05; } p_rghFinal { $p_rgh; relTol 0; } \"(U|T)\" { solver PBiCGStab; preconditioner DILU; "
          "tolerance 1e-6; relTol 0; } \"(U|T)Final\" { $U; } }\n" + pimple)
    elif app == "pimpleFoam":
        w("0/p", "volScalarField", "dimensions [0 2 -2 0 0 0 0]; internalField uniform 0;\n"
          "boundaryField { \".*\" { type zeroGradient; } }")
        w("constant/transportProperties", "dictionary", "transportModel Newtonian; nu 1.5e-05;")
        w("constant/turbulenceProperties", "dictionary", "simulationType laminar;")
        w("system/fvSchemes", "dictionary", lap + "divSchemes { default none; div(phi,U) Gauss linearUpwind grad(U); "
          "div((nuEff*dev2(T(grad(U))))) Gauss linear; }")
        w("system/fvSolution", "dictionary", "solvers { p { solver GAMG; smoother GaussSeidel; tolerance 1e-6; "
          "relTol 0.05; } pFinal { $p; relTol 0; } \"(U|UFinal)\" { solver PBiCGStab; preconditioner DILU; "
          "tolerance 1e-6; relTol 0; } }\n" + pimple)
    else:
        drift_flux_fields(w, alpha=0.0, g_y=0.0, v0_y=0.0)
        w("system/fvSchemes", "dictionary",
          lap + """divSchemes { default none; div(rhoPhi,U) Gauss linearUpwind grad(U);
div(tauDm) Gauss linear; "div\\(phi,alpha.*\\)" Gauss vanLeer; "div\\(phirb,alpha.*\\)" Gauss linear;
div(((rho*nuEff)*dev2(T(grad(U))))) Gauss linear; }""")
        w("system/fvSolution", "dictionary", """solvers {
"alpha.*" { nAlphaCorr 2; nAlphaSubCycles 1; MULESCorr yes; nLimiterIter 3; alphaApplyPrevCorr yes;
            solver smoothSolver; smoother symGaussSeidel; tolerance 1e-6; relTol 0; minIter 1; }
"alpha.*Diffusion" { solver PCG; preconditioner DIC; tolerance 1e-6; relTol 0; minIter 1; }
p_rgh { solver GAMG; tolerance 1e-6; relTol 0.05; smoother GaussSeidel; nCellsInCoarsestLevel 20; }
p_rghFinal { $p_rgh; relTol 0; }
"(U|k|epsilon)" { solver PBiCGStab; preconditioner DILU; tolerance 1e-6; relTol 0.1; }
"(U|k|epsilon)Final" { $U; relTol 0; } }
""" + pimple)
    run(case, "blockMesh", log="blockMesh")
    nonorth, ok = non_orthogonality(case)
    return case, nonorth, ok, app


def castellated_chamber(out, mesh_dir, steps):
    """Case 6 (module docstring): a castellated hex mesh of the hybridizer from its STL walls,
    driftFluxFoam with MRF, particles and gravity."""
    geo = read_json(os.path.join(mesh_dir, "geometry.json"))
    case = os.path.join(out, "chamber-castellated-driftFluxFoam")
    os.makedirs(os.path.join(case, "0"))
    castellated.write_dicts(case, geo, 25)        # 4 mm cubes at scale 1, the mixture cases' mesh
    castellated.copy_surfaces(mesh_dir, case)
    w = lambda rel, cls, body: write_text_atomic(os.path.join(case, rel),  # noqa: E731
        HEADER.format(cls=cls, obj=os.path.basename(rel)) + body + "\n")
    tau = 2330 * (20e-6) ** 2 / (18 * 1.8e-5)        # Stokes relaxation time of a 20 um silicon particle
    w("system/controlDict", "dictionary",
      f"""application driftFluxFoam; startFrom startTime; startTime 0; stopAt endTime;
endTime {steps * 2e-5:g}; deltaT 2e-5; writeControl timeStep; writeInterval 100000; purgeWrite 0;
writeFormat ascii; writePrecision 6; writeCompression off; timeFormat general; timePrecision 6;
runTimeModifiable no; adjustTimeStep no; maxCo 1; maxDeltaT 1;""")
    w("0/U", "volVectorField", "dimensions [0 1 -1 0 0 0 0]; internalField uniform (0 0 0);\n"
      "boundaryField { \".*\" { type noSlip; } }")
    drift_flux_fields(w, alpha=0.01, g_y=-GRAVITY, v0_y=-tau * GRAVITY)
    w("constant/MRFProperties", "dictionary", "MRF1 { cellZone rotor_zone; active yes; nonRotatingPatches (chamber); "
      "origin (0 0 0); axis (0 0 1); omega 523.598775598; }")
    lid = os.path.join(out, "lid-driftFluxFoam")
    for f in ("fvSchemes", "fvSolution"):
        shutil.copy(os.path.join(lid, "system", f), os.path.join(case, "system", f))
    run(case, "blockMesh", log="blockMesh")
    run(case, "snappyHexMesh", "-overwrite", log="snappyHexMesh")
    nonorth, ok = non_orthogonality(case)
    return case, nonorth, ok, "driftFluxFoam"


def alpha_range(case, app):
    text = read_text(os.path.join(case, f"log.{app}"), errors="replace")
    m = re.findall(r"Min\(alpha\.particles\) = (\S+)\s+Max\(alpha\.particles\) = (\S+)", text)
    return (min(float(a) for a, _ in m), max(float(b) for _, b in m)) if m else None


def verdict(co, rc, log_text):
    """'stable', 'DIVERGED at Courant print k' (the k-th 'Courant Number' line of the log,
    one per time step after the solver's initial one(s), beyond 1e3 or NaN, or a
    floating-point exception), or 'FAILED' (any other stop: a missing keyword, a bad mesh --
    not a divergence)."""
    k = next((i for i, c in enumerate(co) if not c < 1e3), None)
    if k is not None:
        return f"DIVERGED at Courant print {k + 1}"
    if rc != 0 and "sigFpe" in log_text:
        return f"DIVERGED after Courant print {len(co)} (floating-point exception)"
    if rc != 0 or not co:
        return f"FAILED (exit {rc}): see the log"
    return "stable"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("--steps", type=int, default=30)
    ap.add_argument("--chamber", help="a folder written by meshes/hybridizer.py: also case 6 (about 1 min a step "
                    "hundred on one core)")
    ap.add_argument("--chamber-steps", type=int, default=100)
    a = ap.parse_args(argv)
    if os.path.exists(a.out) and os.listdir(a.out):
        print(f"drift_probe: {a.out} is not empty: give a new folder", file=sys.stderr)
        return 2
    if not os.path.isdir(DAMBREAK):
        print(f"drift_probe: {DAMBREAK} is missing: install the Debian package openfoam-examples", file=sys.stderr)
        return 2
    os.makedirs(a.out, exist_ok=True)
    cases = [dambreak(a.out, False, a.steps), dambreak(a.out, True, a.steps),
             lid_box(a.out, "driftFluxFoam", False, a.steps), lid_box(a.out, "driftFluxFoam", True, a.steps),
             lid_box(a.out, "pimpleFoam", True, a.steps),
             lid_box(a.out, "buoyantBoussinesqPimpleFoam", False, a.steps),
             lid_box(a.out, "buoyantBoussinesqPimpleFoam", True, a.steps)]
    if a.chamber:
        cases.append(castellated_chamber(a.out, a.chamber, a.chamber_steps))
    rows = []
    for case, nonorth, ok, app in cases:
        r = run(case, app, log=app)
        co = courant(case, app)
        co = co if case.endswith("castellated-driftFluxFoam") else co[: a.steps + 1]
        v = verdict(co, r.returncode, read_text(os.path.join(case, f"log.{app}"), errors="replace"))
        rows.append({"case": os.path.basename(case), "solver": app, "non_orthogonality_max_deg": nonorth,
                     "checkMesh_ok": ok, "exit_code": r.returncode, "max_courant_per_step": co, "verdict": v,
                     "alpha_range": alpha_range(case, app) if app == "driftFluxFoam" else None})
        print(f"{os.path.basename(case):28s} {app:14s} non-orthogonality {nonorth:5.1f} deg, mesh "
              f"{'OK' if ok else 'NOT OK'}: {v}; max Co as printed: " + " ".join(f"{c:.3g}" for c in co[:5])
              + (f"; largest over {len(co)} steps {max(co):.3g}" if len(co) > 6 else "")
              + (f"; alpha in [{rows[-1]['alpha_range'][0]:.6g}, {rows[-1]['alpha_range'][1]:.6g}]"
                 if rows[-1]["alpha_range"] else ""))
    write_json_atomic(os.path.join(a.out, "probe.json"), rows, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(run_stage(main))
