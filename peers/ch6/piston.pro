// Axisymmetric magnetostatics of the chapter-7 piston in the flux function psi = r A_phi (B =
// curl A, the flux through a circle of radius r is 2 pi psi): the weak form over the meridian
// plane
//   Int nu(B^2)/r grad(psi).grad(v) dr dz = Int J v dr dz,  B^2 = |grad psi|^2 / r^2,
// psi = 0 on the axis and far away, solved by Newton's method with the exact Jacobian
//   d/dpsi [nu(B^2)/r grad psi] = nu/r I + 2 nu'(B^2)/r^3 grad psi (x) grad psi
// until the relative increment is below 1e-9 (second order stalls near 1e-10 in round-off; a
// linear case converges in one step).
// nonlinear = 0: relative permeabilities core 1000 (SAE 1018 linearised), MR fluid 5;
// nonlinear = 1: the piston (SAE 1018) and the fluid (MRF-132DG) follow the dense B-H tables of
// bh.pro (peers/ch6/getdp.py writes it from the tables `mrlab magnetics bh-table` exports: nu
// and the energy density w = Int H dB as functions of B^2, linearly interpolated). The cylinder
// wall is linear (mu_r 2000) in both. elem_order = 1: first-order nodal elements; 2: the
// hierarchical second-order edge functions added (BF_Node_2E) on the same straight-sided mesh.
DefineConstant[ nonlinear = 0, elem_order = 1, coil_current = 0.4 ];
Group {
  Core = Region[1]; Coil = Region[2]; Fluid = Region[3]; Wall = Region[4]; Air = Region[5];
  Dir = Region[10];
  Domain = Region[{Core, Coil, Fluid, Wall, Air}];
  DomainNL = Region[{Core, Fluid}];
}
If (nonlinear)
  Include "bh.pro";
EndIf
Function {
  mu0 = 1.25663706212e-6;
  If (nonlinear)
    nu[Core] = InterpolationLinear[$1]{ListAlt[b2_steel(), nu_steel()]};
    dnudb2[Core] = dInterpolationLinear[$1]{ListAlt[b2_steel(), nu_steel()]};
    w[Core] = InterpolationLinear[$1]{ListAlt[b2_steel(), w_steel()]};
    nu[Fluid] = InterpolationLinear[$1]{ListAlt[b2_fluid(), nu_fluid()]};
    dnudb2[Fluid] = dInterpolationLinear[$1]{ListAlt[b2_fluid(), nu_fluid()]};
    w[Fluid] = InterpolationLinear[$1]{ListAlt[b2_fluid(), w_fluid()]};
  Else
    nu[Core] = 1/(1000*mu0); nu[Fluid] = 1/(5*mu0);
    dnudb2[DomainNL] = 0;
    w[DomainNL] = 0.5*nu[]*$1;
  EndIf
  nu[Wall] = 1/(2000*mu0); nu[Coil] = 1/mu0; nu[Air] = 1/mu0;
  w[Region[{Coil, Wall, Air}]] = 0.5*nu[]*$1;
  // 300 turns over the 7 mm x 26 mm window
  js[Coil] = 300*coil_current/(7e-3*26e-3);
}
Constraint { { Name Psi0; Case { { Region Dir; Value 0; } } } }
FunctionSpace {
  { Name H1; Type Form0;
    BasisFunction {
      { Name sn; NameOfCoef psin; Function BF_Node; Support Domain; Entity NodesOf[All]; }
      If (elem_order == 2)
        { Name sn2; NameOfCoef psin2; Function BF_Node_2E; Support Domain; Entity EdgesOf[All]; }
      EndIf
    }
    Constraint {
      { NameOfCoef psin; EntityType NodesOf; NameOfConstraint Psi0; }
      If (elem_order == 2)
        { NameOfCoef psin2; EntityType EdgesOf; NameOfConstraint Psi0; }
      EndIf
    } }
}
Jacobian { { Name Vol; Case { { Region All; Jacobian Vol; } } } }
Integration { { Name I1; Case { { Type Gauss; Case { { GeoElement Triangle; NumberOfPoints 12; } } } } } }
Formulation {
  { Name F; Type FemEquation;
    Quantity { { Name psi; Type Local; NameOfSpace H1; } }
    Equation {
      Galerkin { [ nu[SquNorm[{d psi}]/X[]^2]/X[] * Dof{d psi}, {d psi} ]; In Domain; Jacobian Vol; Integration I1; }
      Galerkin { JacNL[ 2*dnudb2[SquNorm[{d psi}]/X[]^2]/X[]^3 * SquDyadicProduct[{d psi}] * Dof{d psi}, {d psi} ]; In DomainNL; Jacobian Vol; Integration I1; }
      Galerkin { [ -js[], {psi} ]; In Coil; Jacobian Vol; Integration I1; }
    } }
}
Resolution {
  { Name R; System { { Name A; NameOfFormulation F; } }
    Operation {
      InitSolution[A];
      IterativeLoop[60, 1e-9, 1] { GenerateJac[A]; SolveJac[A]; }
      SaveSolution[A];
    } }
}
PostProcessing {
  { Name P; NameOfFormulation F;
    Quantity {
      { Name psi; Value { Local { [ {psi} ]; In Domain; Jacobian Vol; } } }
      { Name b; Value { Local { [ Norm[{d psi}]/X[] ]; In Domain; Jacobian Vol; } } }
      { Name energy; Value { Integral { [ 2*Pi*X[] * w[SquNorm[{d psi}]/X[]^2] ]; In Domain; Jacobian Vol; Integration I1; } } }
    } }
}
PostOperation {
  { Name Po; NameOfPostProcessing P;
    Operation {
      // the gap centreline r = 15.5 mm over the piston (z = -15..15 mm)
      Print[ b, OnLine { {15.5e-3, -15e-3, 0} {15.5e-3, 15e-3, 0} } {6000}, Format SimpleTable, File "line.txt" ];
      Print[ psi, OnPoint {15e-3, 13e-3, 0}, Format SimpleTable, File "psi_coil_edge.txt" ];
      Print[ psi, OnPoint {15e-3, 15e-3, 0}, Format SimpleTable, File "psi_piston_end.txt" ];
      Print[ energy[Domain], OnGlobal, Format Table, File "energy.txt" ];
    } }
}
