//! Numerical building blocks shared by the models: Gauss–Legendre quadrature ([`quad`]),
//! the bracketed secant root finder ([`roots`]), real roots of low-degree polynomials
//! ([`poly`]).

pub(crate) mod poly;
pub mod quad;
pub(crate) mod roots;
