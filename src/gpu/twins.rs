//! One definition for a host record in both precisions (`real_twins!`).

/// The host records of the shader in both precisions from one definition: each field is
/// `u32` or `real` (f32 in the first struct, f64 in the second, as WGSL's `alias real`), and
/// `From<&Twin64> for Twin` rounds the reals to f32. Each use is kept in sync with a struct of a
/// shader (shaders/steady/bindings.wgsl, shaders/general.wgsl); tests/shaders.rs checks
/// both layouts against naga's reflection of the composed shader.
macro_rules! real_twins {
    (
        $(#[$m:meta])*
        pub struct $n32:ident / $n64:ident {
            $( $(#[$fm:meta])* $f:ident : $t:tt ),* $(,)?
        }
    ) => {
        $(#[$m])*
        #[repr(C)]
        #[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable, PartialEq, Default)]
        pub struct $n32 {
            $( $(#[$fm])* pub $f: real_twins!(@f32 $t), )*
        }

        $(#[$m])*
        ///
        /// The f64 build's (`real` = f64).
        #[repr(C)]
        #[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable, PartialEq, Default)]
        pub struct $n64 {
            $( $(#[$fm])* pub $f: real_twins!(@f64 $t), )*
        }

        impl From<&$n64> for $n32 {
            /// The same record with its reals rounded to f32.
            fn from(p: &$n64) -> $n32 {
                $n32 { $( $f: real_twins!(@round $t, p.$f), )* }
            }
        }
    };
    (@f32 u32) => { u32 };
    (@f32 real) => { f32 };
    (@f64 u32) => { u32 };
    (@f64 real) => { f64 };
    (@round u32, $e:expr) => { $e };
    (@round real, $e:expr) => { $e as f32 };
}
