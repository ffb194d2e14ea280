//! Arm models for tauwatch (in progress).
