//! Rust structs with a generated WGSL twin: [`WgslType`] (a type's WGSL spelling),
//! [`GpuStruct`] (a struct's fields as Rust lays them out, and its WGSL declaration) and
//! `gpu_struct!`, which declares both from one field list ([`crate::model::gpu_data`] uses it).

use glam::{Mat4, UVec2, UVec3, Vec3, Vec4};

/// A Rust type with a WGSL spelling.
pub trait WgslType {
    /// The WGSL type, e.g. `vec3<f32>`.
    fn wgsl() -> String;
}

macro_rules! wgsl_scalar {
    ($($ty:ty => $name:literal),+ $(,)?) => {
        $(impl WgslType for $ty {
            fn wgsl() -> String {
                $name.to_string()
            }
        })+
    };
}
wgsl_scalar!(
    f32 => "f32",
    u32 => "u32",
    Vec3 => "vec3<f32>",
    Vec4 => "vec4<f32>",
    UVec2 => "vec2<u32>",
    UVec3 => "vec3<u32>",
    Mat4 => "mat4x4<f32>",
);

impl<T: WgslType, const N: usize> WgslType for [T; N] {
    fn wgsl() -> String {
        format!("array<{}, {N}>", T::wgsl())
    }
}

/// One field of a [`GpuStruct`] as Rust lays it out.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GpuField {
    /// Field name, the same in Rust and WGSL.
    pub name: &'static str,
    /// WGSL type.
    pub wgsl_type: String,
    /// Byte offset in the Rust struct.
    pub offset: usize,
    /// Byte size in the Rust struct.
    pub size: usize,
    /// The field's doc comment (copied into the generated WGSL).
    pub doc: &'static str,
}

/// A struct whose WGSL twin is generated from its Rust definition.
pub trait GpuStruct: bytemuck::Pod {
    /// The WGSL struct name.
    const WGSL_NAME: &'static str;
    /// The fields in declaration order.
    fn fields() -> Vec<GpuField>;

    /// The WGSL declaration, field docs as comments.
    fn wgsl_decl() -> String {
        let mut out = format!("struct {} {{\n", Self::WGSL_NAME);
        for f in Self::fields() {
            for line in f.doc.lines().map(str::trim).filter(|l| !l.is_empty()) {
                out.push_str(&format!("    // {line}\n"));
            }
            out.push_str(&format!("    {}: {},\n", f.name, f.wgsl_type));
        }
        out.push_str("}\n");
        out
    }
}

/// Declares a [`GpuStruct`]: the Rust struct and, from the same field list, its WGSL twin.
macro_rules! gpu_struct {
    (
        $(#[doc = $doc:literal])*
        pub struct $name:ident as $wgsl:literal {
            $(
                $(#[doc = $fdoc:literal])*
                pub $field:ident : $ty:ty,
            )+
        }
    ) => {
        $(#[doc = $doc])*
        #[doc = concat!("\n\nWGSL: `struct ", $wgsl, "`, generated from this definition.")]
        #[repr(C)]
        #[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
        pub struct $name {
            $( $(#[doc = $fdoc])* pub $field: $ty, )+
        }

        impl GpuStruct for $name {
            const WGSL_NAME: &'static str = $wgsl;
            fn fields() -> Vec<GpuField> {
                vec![$(GpuField {
                    name: stringify!($field),
                    wgsl_type: <$ty as WgslType>::wgsl(),
                    offset: std::mem::offset_of!($name, $field),
                    size: std::mem::size_of::<$ty>(),
                    doc: concat!($($fdoc, "\n",)*),
                },)+]
            }
        }

        impl WgslType for $name {
            fn wgsl() -> String {
                $wgsl.to_string()
            }
        }
    };
}
pub(crate) use gpu_struct;
