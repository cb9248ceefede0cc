// Axisymmetric magnetostatics in the flux function psi = r A_phi (B = curl A, the flux through
// a circle of radius r is 2 pi psi), linear materials: the weak form over the meridian plane
//   Int nu/r grad(psi).grad(v) dr dz = Int J v dr dz,   psi = 0 on the axis and far away.
// Relative permeabilities: core (SAE 1018, linearised) 1000, MR fluid 5, cylinder 2000.
// elem_order = 1: first-order nodal elements; 2: the hierarchical second-order edge functions
// added (BF_Node_2E) on the same straight-sided mesh.
DefineConstant[ elem_order = 1 ];
Group {
  Core = Region[1]; Coil = Region[2]; Fluid = Region[3]; Wall = Region[4]; Air = Region[5];
  Dir = Region[10];
  Domain = Region[{Core, Coil, Fluid, Wall, Air}];
}
Function {
  mu0 = 1.25663706212e-6;
  nu[Core] = 1/(1000*mu0); nu[Fluid] = 1/(5*mu0); nu[Wall] = 1/(2000*mu0);
  nu[Coil] = 1/mu0; nu[Air] = 1/mu0;
  // 300 turns x 0.4 A over the 7 mm x 26 mm window
  js[Coil] = 300*0.4/(7e-3*26e-3);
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
      Galerkin { [ nu[]/X[] * Dof{d psi}, {d psi} ]; In Domain; Jacobian Vol; Integration I1; }
      Galerkin { [ -js[], {psi} ]; In Coil; Jacobian Vol; Integration I1; }
    } }
}
Resolution { { Name R; System { { Name A; NameOfFormulation F; } } Operation { Generate[A]; Solve[A]; SaveSolution[A]; } } }
PostProcessing {
  { Name P; NameOfFormulation F;
    Quantity {
      { Name psi; Value { Local { [ {psi} ]; In Domain; Jacobian Vol; } } }
      { Name b; Value { Local { [ Norm[{d psi}]/X[] ]; In Domain; Jacobian Vol; } } }
      { Name energy; Value { Integral { [ Pi * nu[] * SquNorm[{d psi}]/X[] ]; In Domain; Jacobian Vol; Integration I1; } } }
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
