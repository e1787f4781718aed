//! The std140 and std430 layout rules of the OpenGL specification
//! (GL 4.6, section 7.6.2.2, "Standard Uniform Block Layout"), over GLSL types
//! as written. Independent of naga on purpose: this is what a GL application
//! writes into its buffers.
//!
//! Rule numbers below are the specification's.

use serde::Serialize;

use crate::types::GlslType;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Rules {
    Std140,
    Std430,
}

/// Size and alignment of a type in a buffer, with the strides that matter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Layout {
    /// Base alignment.
    pub align: u32,
    /// Bytes the member occupies (for an array: count * stride; for a struct:
    /// rounded up to its alignment).
    pub size: u32,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub array_stride: Option<u32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub matrix_stride: Option<u32>,
}

/// `n` rounded up to a multiple of `align`. Sizes here saturate at
/// `u32::MAX` rather than wrap: a type too large for any buffer (an array
/// of 2^31 elements) is refused by its size ([`MAX_UNIFORM_BLOCK`]), never
/// laid out at a wrapped offset.
pub fn round_up(n: u32, align: u32) -> u32 {
    let align = align.max(1);
    n.div_ceil(align).saturating_mul(align)
}

/// The most bytes a uniform block may hold: WebGPU's default (and
/// guaranteed) `maxUniformBufferBindingSize`, which wgpu requests too. A
/// GL application's block above it cannot be bound as one uniform buffer
/// by a WebGPU device.
pub const MAX_UNIFORM_BLOCK: u32 = 64 << 10;

/// Rules 4 and 9 of std140 round array elements and structs up to the base
/// alignment of a vec4; std430 does not.
fn vec4_round(align: u32, rules: Rules) -> u32 {
    match rules {
        Rules::Std140 => round_up(align, 16),
        Rules::Std430 => align,
    }
}

/// The layout of `ty` under `rules`. Runtime-sized arrays count one element.
pub fn layout_of(ty: &GlslType, rules: Rules) -> Layout {
    let plain = |align, size| Layout {
        align,
        size,
        array_stride: None,
        matrix_stride: None,
    };
    match ty {
        // Rule 1: a scalar of N bytes has base alignment N.
        GlslType::Scalar { scalar } => plain(scalar.size(), scalar.size()),
        // Rules 2 and 3: vec2 aligns to 2N, vec3 and vec4 to 4N.
        GlslType::Vector { scalar, size } => {
            let n = scalar.size();
            let align = if *size == 2 { 2 * n } else { 4 * n };
            plain(align, size * n)
        }
        // Rule 5: a column-major CxR matrix is an array of C vectors of R components.
        GlslType::Matrix {
            scalar,
            columns,
            rows,
        } => {
            let column = layout_of(
                &GlslType::Vector {
                    scalar: *scalar,
                    size: *rows,
                },
                rules,
            );
            let stride = vec4_round(round_up(column.size, column.align), rules);
            Layout {
                align: vec4_round(column.align, rules),
                size: stride.saturating_mul(*columns),
                array_stride: None,
                matrix_stride: Some(stride),
            }
        }
        // Rule 4 (and 6, 8, 10 for arrays of matrices and structs): the
        // element's alignment, rounded to a vec4 in std140, is the stride.
        GlslType::Array { element, len } => {
            let e = layout_of(element, rules);
            let align = vec4_round(e.align, rules);
            let stride = round_up(e.size, align);
            Layout {
                align,
                size: stride.saturating_mul(len.unwrap_or(1)),
                array_stride: Some(stride),
                matrix_stride: e.matrix_stride,
            }
        }
        // Rule 9: a struct aligns to its largest member, rounded to a vec4 in
        // std140, and its size is padded to that alignment.
        GlslType::Struct { fields, .. } => {
            let (end, align) = fields_end(fields.iter().map(|(_, t)| t), rules);
            let align = vec4_round(align, rules);
            plain(align, round_up(end, align))
        }
        GlslType::Opaque { .. } => plain(1, 0),
    }
}

/// The end of the last member and the largest alignment of a member list.
fn fields_end<'a>(fields: impl Iterator<Item = &'a GlslType>, rules: Rules) -> (u32, u32) {
    let mut offset = 0;
    let mut max_align = 1;
    for t in fields {
        let l = layout_of(t, rules);
        offset = round_up(offset, l.align).saturating_add(l.size);
        max_align = max_align.max(l.align);
    }
    (offset, max_align)
}

/// A member placed in a block.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Placed {
    pub offset: u32,
    #[serde(flatten)]
    pub layout: Layout,
}

/// Offsets of a block's members, and the block's size.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct BlockLayout {
    pub members: Vec<Placed>,
    /// End of the last member: the `GL_UNIFORM_BLOCK_DATA_SIZE` glslang
    /// reports, and what a GL application typically allocates.
    pub size: u32,
    /// The size rounded up to the block's alignment (the block as a struct).
    pub padded_size: u32,
}

/// Lays out a block's members one after another (rule 9 applied to the block).
pub fn block_layout<'a>(
    members: impl IntoIterator<Item = &'a GlslType>,
    rules: Rules,
) -> BlockLayout {
    let mut offset = 0;
    let mut max_align = 1;
    let mut placed = Vec::new();
    for t in members {
        let l = layout_of(t, rules);
        let at = round_up(offset, l.align);
        placed.push(Placed {
            offset: at,
            layout: l,
        });
        offset = at.saturating_add(l.size);
        max_align = max_align.max(l.align);
    }
    let align = vec4_round(max_align, rules);
    BlockLayout {
        members: placed,
        size: offset,
        padded_size: round_up(offset, align),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::types::Scalar;

    fn float() -> GlslType {
        GlslType::scalar(Scalar::Float)
    }
    fn vec(n: u32) -> GlslType {
        GlslType::vector(Scalar::Float, n)
    }
    fn offsets(tys: &[GlslType], rules: Rules) -> (Vec<u32>, u32) {
        let b = block_layout(tys, rules);
        (b.members.iter().map(|m| m.offset).collect(), b.size)
    }

    #[test]
    fn vec3_followed_by_float_packs_at_12() {
        assert_eq!(
            offsets(&[vec(3), float()], Rules::Std140),
            (vec![0, 12], 16)
        );
    }

    #[test]
    fn scalar_and_vec2_arrays_have_stride_16_in_std140_only() {
        let f4 = GlslType::array(float(), 4);
        let v2 = GlslType::array(vec(2), 3);
        assert_eq!(layout_of(&f4, Rules::Std140).array_stride, Some(16));
        assert_eq!(layout_of(&f4, Rules::Std430).array_stride, Some(4));
        assert_eq!(layout_of(&v2, Rules::Std140).array_stride, Some(16));
        assert_eq!(layout_of(&v2, Rules::Std430).array_stride, Some(8));
        assert_eq!(
            offsets(&[f4.clone(), float()], Rules::Std140),
            (vec![0, 64], 68)
        );
        assert_eq!(offsets(&[f4, float()], Rules::Std430), (vec![0, 16], 20));
    }

    #[test]
    fn matrices() {
        let m3 = layout_of(&GlslType::matrix(3, 3), Rules::Std140);
        assert_eq!((m3.align, m3.size, m3.matrix_stride), (16, 48, Some(16)));
        let m4 = layout_of(&GlslType::matrix(4, 4), Rules::Std140);
        assert_eq!((m4.align, m4.size), (16, 64));
        // mat2: columns padded to 16 in std140, 8 in std430.
        let m2 = layout_of(&GlslType::matrix(2, 2), Rules::Std140);
        assert_eq!((m2.align, m2.size, m2.matrix_stride), (16, 32, Some(16)));
        let m2 = layout_of(&GlslType::matrix(2, 2), Rules::Std430);
        assert_eq!((m2.align, m2.size, m2.matrix_stride), (8, 16, Some(8)));
        // mat4x3: four vec3 columns, each padded to 16.
        let m43 = layout_of(&GlslType::matrix(4, 3), Rules::Std430);
        assert_eq!((m43.size, m43.matrix_stride), (64, Some(16)));
    }

    #[test]
    fn structs_round_to_16_in_std140() {
        let s = GlslType::Struct {
            name: "S".into(),
            fields: vec![("a".into(), float())],
        };
        assert_eq!(
            offsets(&[s.clone(), float()], Rules::Std140),
            (vec![0, 16], 20)
        );
        assert_eq!(
            offsets(&[s.clone(), float()], Rules::Std430),
            (vec![0, 4], 8)
        );
        // The glslang oracle on this exact block: s@0 b@16 c@32 d@44 arr@48 e@80, size 84.
        let arr = GlslType::array(s.clone(), 2);
        let tys = [s, float(), vec(3), float(), arr, float()];
        assert_eq!(
            offsets(&tys, Rules::Std140),
            (vec![0, 16, 32, 44, 48, 80], 84)
        );
    }

    #[test]
    fn int_and_bool_members_are_four_bytes() {
        let tys = [
            vec(4),
            GlslType::scalar(Scalar::Float),
            GlslType::scalar(Scalar::Int),
            GlslType::scalar(Scalar::Bool),
        ];
        assert_eq!(offsets(&tys, Rules::Std140), (vec![0, 16, 20, 24], 28));
    }

    #[test]
    fn materials_block_of_the_notes_is_72_bytes_padded_to_80() {
        let tys = [
            vec(4),
            vec(4),
            vec(4),
            vec(4),
            float(),
            GlslType::scalar(Scalar::Int),
        ];
        let b = block_layout(&tys, Rules::Std140);
        assert_eq!((b.size, b.padded_size), (72, 80));
        assert_eq!(b.members[5].offset, 68);
    }
}
