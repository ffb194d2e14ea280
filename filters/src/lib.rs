//! # filters
//!
//! The filters tauwatch observers use, each declared in one line with
//! [`transfer_function!`](observer_core::transfer_function), with constructors from cut-off
//! frequencies in Hz that validate their arguments against the sample period.
#![cfg_attr(not(feature = "std"), no_std)]

pub mod cutoff;
pub mod designs;
pub mod paper;

pub use cutoff::CutoffError;
pub use designs::*;
