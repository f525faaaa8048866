//! Fast SH products and squares of orders 3 and 4, f32 and f64 (NOTES.md section 6; SHEXP's
//! product series and HYB squaring, PG07 eq. 4).
//!
//! The kernels are straight-line code generated from the sparse Gaunt tensor by
//! [`crate::codegen`] (see there for the scheme and operation counts) and checked in as
//! `product_gen.rs`; they equal [`crate::gaunt::Gaunt::product`] up to rounding.

#[rustfmt::skip]
#[path = "product_gen.rs"]
mod generated;

pub use generated::{
    mul16, mul16_f64, mul9, mul9_f64, square16, square16_f64, square9, square9_f64,
};
