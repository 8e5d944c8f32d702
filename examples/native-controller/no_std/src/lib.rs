//! The goto hierarchy compiled to Rust, in a `#![no_std]` crate: what a microcontroller
//! build links. `cargo build -p native-controller-no-std` (alone, so no other member turns
//! the runtime's `perception` feature on) builds it without std or nalgebra; `cargo tree -p
//! native-controller-no-std -e normal` shows the runtime, libm and serde only.

#![no_std]
#![deny(warnings)]

/// examples/nav/goto.trp.
pub mod goto {
    include!(concat!(env!("OUT_DIR"), "/goto.rs"));
}
