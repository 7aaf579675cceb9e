//! Finite elements on simplicial surfaces (Polthier §1.4 and §2, Wardetzky §2.1): the conforming
//! space S_h (`P1`, values at vertices) and the non-conforming Crouzeix–Raviart space S*_h (`Cr`,
//! values at edge midpoints), their stiffness and mass matrices and the other discrete Laplacians.
