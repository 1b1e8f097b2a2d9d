//! Raw sample decoding shared by the readers: bytes or typed samples to `f32` heights with
//! scale, offset and a no-data value, in one pass and one allocation.
//!
//! Entry points: [`SampleType`], [`Endian`], [`Transform`], [`decode_bytes`],
//! [`decode_slice`]. May touch: nothing outside this module.

/// A raw sample type of a raster file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum SampleType {
    /// Unsigned 8-bit integer.
    U8,
    /// Signed 8-bit integer.
    I8,
    /// Unsigned 16-bit integer.
    U16,
    /// Signed 16-bit integer.
    I16,
    /// Unsigned 32-bit integer.
    U32,
    /// Signed 32-bit integer.
    I32,
    /// IEEE 754 single.
    F32,
    /// IEEE 754 double.
    F64,
}

impl SampleType {
    /// Bytes per sample.
    pub(crate) fn size(self) -> usize {
        match self {
            Self::U8 | Self::I8 => 1,
            Self::U16 | Self::I16 => 2,
            Self::U32 | Self::I32 | Self::F32 => 4,
            Self::F64 => 8,
        }
    }

    /// `value` rounded to this type, as the raw samples would hold it (for no-data
    /// comparisons); `None` when no sample of this type can equal it.
    pub(crate) fn representable(self, value: f64) -> Option<f64> {
        let int_range = |lo: f64, hi: f64| {
            (value.fract() == 0.0 && (lo..=hi).contains(&value)).then_some(value)
        };
        match self {
            Self::U8 => int_range(0.0, 255.0),
            Self::I8 => int_range(-128.0, 127.0),
            Self::U16 => int_range(0.0, 65535.0),
            Self::I16 => int_range(-32768.0, 32767.0),
            Self::U32 => int_range(0.0, 4_294_967_295.0),
            Self::I32 => int_range(-2_147_483_648.0, 2_147_483_647.0),
            Self::F32 => Some(f64::from(value as f32)),
            Self::F64 => Some(value),
        }
    }
}

/// Byte order of multi-byte samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Endian {
    /// Least significant byte first.
    Little,
    /// Most significant byte first.
    Big,
}

/// What turns a raw sample into a height: `h = raw × scale + offset`, raw values equal to
/// `nodata` (NaN matches NaN) become holes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Transform {
    /// Multiplier applied to raw samples.
    pub scale: f64,
    /// Added after scaling, metres.
    pub offset: f64,
    /// Raw no-data value, already rounded to the sample type.
    pub nodata: Option<f64>,
}

impl Transform {
    /// The identity: no scale, no offset, no no-data value.
    pub(crate) const IDENTITY: Self = Self {
        scale: 1.0,
        offset: 0.0,
        nodata: None,
    };
}

/// One typed sample.
trait Sample: Copy {
    /// Bytes per sample.
    const SIZE: usize;
    /// Decodes one little-endian sample from exactly `SIZE` bytes.
    fn from_le(b: &[u8]) -> Self;
    /// Decodes one big-endian sample from exactly `SIZE` bytes.
    fn from_be(b: &[u8]) -> Self;
    /// The sample as f64 (exact for every type here).
    fn to_f64(self) -> f64;
}

macro_rules! impl_sample {
    ($($t:ty),*) => {$(
        impl Sample for $t {
            const SIZE: usize = std::mem::size_of::<$t>();
            #[inline]
            fn from_le(b: &[u8]) -> Self {
                let mut a = [0u8; std::mem::size_of::<$t>()];
                a.copy_from_slice(b);
                <$t>::from_le_bytes(a)
            }
            #[inline]
            fn from_be(b: &[u8]) -> Self {
                let mut a = [0u8; std::mem::size_of::<$t>()];
                a.copy_from_slice(b);
                <$t>::from_be_bytes(a)
            }
            #[inline]
            fn to_f64(self) -> f64 {
                f64::from(self)
            }
        }
    )*};
}
impl_sample!(u8, i8, u16, i16, u32, i32, f32, f64);

/// Heights (NaN in holes) and the no-data mask (`None` without holes).
pub(crate) type Decoded = (Vec<f32>, Option<Vec<bool>>);

/// Collects heights: applies the transform, marks holes; the mask is allocated at the
/// first hole only.
struct Sink {
    /// Heights so far.
    heights: Vec<f32>,
    /// The no-data mask, once a hole was seen.
    mask: Option<Vec<bool>>,
    /// Final number of values.
    len: usize,
    /// The raw-to-height transform.
    t: Transform,
    /// Whether scale is 1 and offset 0.
    identity: bool,
}

impl Sink {
    /// A sink for `len` values.
    #[expect(clippy::float_cmp, reason = "a unit scale is matched exactly")]
    fn new(len: usize, t: Transform) -> Self {
        Self {
            heights: Vec::with_capacity(len),
            mask: None,
            len,
            t,
            identity: t.scale == 1.0 && t.offset == 0.0,
        }
    }

    /// Adds one raw value.
    #[inline]
    #[expect(
        clippy::float_cmp,
        reason = "no-data values are matched exactly, as GDAL does"
    )]
    fn push(&mut self, v: f64) {
        let hole = match self.t.nodata {
            Some(nd) => v == nd || (nd.is_nan() && v.is_nan()),
            None => false,
        };
        if hole {
            let len = self.len;
            let i = self.heights.len();
            self.mask.get_or_insert_with(|| vec![false; len])[i] = true;
            self.heights.push(f32::NAN);
        } else if self.identity {
            self.heights.push(v as f32);
        } else {
            self.heights.push((v * self.t.scale + self.t.offset) as f32);
        }
    }

    /// The heights and mask.
    fn finish(self) -> Decoded {
        (self.heights, self.mask)
    }
}

/// Decodes `rows` rows of `cols` samples from `bytes`, row `r` starting at byte
/// `r × row_stride` (the caller has checked that `bytes` is long enough).
pub(crate) fn decode_bytes(
    bytes: &[u8],
    ty: SampleType,
    endian: Endian,
    cols: usize,
    rows: usize,
    row_stride: usize,
    t: Transform,
) -> Decoded {
    fn go<T: Sample>(
        bytes: &[u8],
        endian: Endian,
        cols: usize,
        rows: usize,
        row_stride: usize,
        t: Transform,
    ) -> Decoded {
        let mut sink = Sink::new(cols * rows, t);
        for r in 0..rows {
            let row = &bytes[r * row_stride..r * row_stride + cols * T::SIZE];
            match endian {
                Endian::Little => {
                    for b in row.chunks_exact(T::SIZE) {
                        sink.push(T::from_le(b).to_f64());
                    }
                }
                Endian::Big => {
                    for b in row.chunks_exact(T::SIZE) {
                        sink.push(T::from_be(b).to_f64());
                    }
                }
            }
        }
        sink.finish()
    }
    match ty {
        SampleType::U8 => go::<u8>(bytes, endian, cols, rows, row_stride, t),
        SampleType::I8 => go::<i8>(bytes, endian, cols, rows, row_stride, t),
        SampleType::U16 => go::<u16>(bytes, endian, cols, rows, row_stride, t),
        SampleType::I16 => go::<i16>(bytes, endian, cols, rows, row_stride, t),
        SampleType::U32 => go::<u32>(bytes, endian, cols, rows, row_stride, t),
        SampleType::I32 => go::<i32>(bytes, endian, cols, rows, row_stride, t),
        SampleType::F32 => go::<f32>(bytes, endian, cols, rows, row_stride, t),
        SampleType::F64 => go::<f64>(bytes, endian, cols, rows, row_stride, t),
    }
}

/// Decodes already typed samples (a TIFF decoder's output).
pub(crate) fn decode_slice<T: Copy + Into<f64>>(raw: &[T], t: Transform) -> Decoded {
    let mut sink = Sink::new(raw.len(), t);
    for &v in raw {
        sink.push(v.into());
    }
    sink.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decodes_both_byte_orders_with_scale_offset_and_nodata() {
        let le: Vec<u8> = [-2i16, 7, -9999, 100]
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        let be: Vec<u8> = [-2i16, 7, -9999, 100]
            .iter()
            .flat_map(|v| v.to_be_bytes())
            .collect();
        let t = Transform {
            scale: 0.5,
            offset: 10.0,
            nodata: Some(-9999.0),
        };
        for (bytes, e) in [(le, Endian::Little), (be, Endian::Big)] {
            let (h, m) = decode_bytes(&bytes, SampleType::I16, e, 2, 2, 4, t);
            assert_eq!(&h[..2], &[9.0, 13.5]);
            assert!(h[2].is_nan());
            assert_eq!(h[3], 60.0);
            assert_eq!(m, Some(vec![false, false, true, false]));
        }
    }

    #[test]
    fn row_stride_skips_prefix_bytes() {
        let bytes = [9u8, 1, 2, 9, 3, 4];
        let (h, m) = decode_bytes(
            &bytes[1..],
            SampleType::U8,
            Endian::Little,
            2,
            2,
            3,
            Transform::IDENTITY,
        );
        assert_eq!(h, vec![1.0, 2.0, 3.0, 4.0]);
        assert!(m.is_none());
    }

    #[test]
    fn nodata_rounds_to_the_sample_type() {
        assert_eq!(SampleType::I16.representable(-9999.5), None);
        assert_eq!(SampleType::U16.representable(-1.0), None);
        assert_eq!(
            SampleType::F32.representable(-3.402_823_466e38),
            Some(f64::from(f32::MIN))
        );
        let (_, m) = decode_slice(
            &[f32::NAN, 1.0],
            Transform {
                nodata: Some(f64::NAN),
                ..Transform::IDENTITY
            },
        );
        assert_eq!(m, Some(vec![true, false]));
    }
}
