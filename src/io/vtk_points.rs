//! Particles with point data as a VTK XML unstructured grid (`.vtu`), which ParaView,
//! VTK and meshio open directly.
//!
//! The file holds one piece: the `N` particles as points (3 coordinates; a 2-D set
//! gets z = 0, a 1-D set lies on the z axis, x = y = 0, as its coordinate is z), `N`
//! `VTK_VERTEX` cells (one per particle, so ParaView shows the points with any
//! representation) and one `Float64` point array per named field.
//!
//! Encoding: every `DataArray` is `format="binary"`, i.e. inline base64 of the raw
//! little-endian values, uncompressed, preceded by its byte count as a `UInt64`
//! (`header_type="UInt64"`); the byte count and the values are base64-encoded
//! separately, as VTK's own writer does (VTK User's Guide, "VTK File Formats", XML
//! binary data). Values are stored bit for bit.

use crate::error::{Error, Result};
use crate::io::atomic::write_atomic_with;
use crate::particles::ParticleSet;
use base64::engine::general_purpose::STANDARD;
use base64::write::EncoderWriter;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};
use quick_xml::Writer;
use std::io::Write;
use std::path::Path;

/// `VTK_VERTEX`, the cell type of a single point (vtkCellType.h).
const VTK_VERTEX: u8 = 1;

/// Writes `set` with the point arrays `fields` (name, one value per particle) as the
/// `.vtu` file `path`, atomically.
///
/// # Errors
/// A field whose length is not the number of particles, or an I/O error naming
/// `path`.
pub fn write_vtu_points(path: &Path, set: &ParticleSet, fields: &[(&str, &[f64])]) -> Result<()> {
    let n = set.len();
    if let Some((name, v)) = fields.iter().find(|(_, v)| v.len() != n) {
        return Err(Error::arg(
            "fields",
            format!("field {name} has {} values for {n} particles", v.len()),
        ));
    }
    let dim = set.dim();
    // The VTK axis of each of the set's axes: 1-D coordinates are z.
    let vtk_axis: Vec<usize> = if dim == 1 {
        vec![2]
    } else {
        (0..dim).collect()
    };
    let point = |i: usize| {
        let mut p = [0.0f64; 3];
        for (a, &k) in vtk_axis.iter().enumerate() {
            p[k] = set.axis(a)[i];
        }
        p
    };
    let count = n.to_string();
    write_atomic_with(path, |w| {
        let mut x = Writer::new_with_indent(w, b' ', 1);
        x.write_event(Event::Decl(BytesDecl::new("1.0", None, None)))?;
        x.write_event(Event::Start(BytesStart::new("VTKFile").with_attributes([
            ("type", "UnstructuredGrid"),
            ("version", "1.0"),
            ("byte_order", "LittleEndian"),
            ("header_type", "UInt64"),
        ])))?;
        x.write_event(Event::Start(BytesStart::new("UnstructuredGrid")))?;
        x.write_event(Event::Start(BytesStart::new("Piece").with_attributes([
            ("NumberOfPoints", count.as_str()),
            ("NumberOfCells", count.as_str()),
        ])))?;
        x.write_event(Event::Start(BytesStart::new("PointData")))?;
        for (name, values) in fields {
            data_array(&mut x, "Float64", Some(name), 1, values.len() * 8, |w| {
                values
                    .iter()
                    .try_for_each(|v| w.write_all(&v.to_le_bytes()))
            })?;
        }
        x.write_event(Event::End(BytesEnd::new("PointData")))?;
        x.write_event(Event::Start(BytesStart::new("Points")))?;
        data_array(&mut x, "Float64", None, 3, n * 24, |w| {
            (0..n).try_for_each(|i| {
                point(i)
                    .iter()
                    .try_for_each(|c| w.write_all(&c.to_le_bytes()))
            })
        })?;
        x.write_event(Event::End(BytesEnd::new("Points")))?;
        x.write_event(Event::Start(BytesStart::new("Cells")))?;
        data_array(&mut x, "Int64", Some("connectivity"), 1, n * 8, |w| {
            (0..n as i64).try_for_each(|i| w.write_all(&i.to_le_bytes()))
        })?;
        data_array(&mut x, "Int64", Some("offsets"), 1, n * 8, |w| {
            (1..=n as i64).try_for_each(|i| w.write_all(&i.to_le_bytes()))
        })?;
        data_array(&mut x, "UInt8", Some("types"), 1, n, |w| {
            (0..n).try_for_each(|_| w.write_all(&[VTK_VERTEX]))
        })?;
        x.write_event(Event::End(BytesEnd::new("Cells")))?;
        x.write_event(Event::End(BytesEnd::new("Piece")))?;
        x.write_event(Event::End(BytesEnd::new("UnstructuredGrid")))?;
        x.write_event(Event::End(BytesEnd::new("VTKFile")))?;
        x.get_mut().write_all(b"\n")
    })
}

/// One `<DataArray format="binary">`: the `bytes` count as a base64 `UInt64`, then
/// the raw values that `fill` writes, base64-encoded as they stream.
fn data_array<W: Write>(
    x: &mut Writer<W>,
    vtk_type: &str,
    name: Option<&str>,
    components: usize,
    bytes: usize,
    fill: impl FnOnce(
        &mut EncoderWriter<'_, base64::engine::GeneralPurpose, &mut W>,
    ) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let comps = components.to_string();
    let mut start = BytesStart::new("DataArray").with_attributes([("type", vtk_type)]);
    if let Some(name) = name {
        start.push_attribute(("Name", name));
    }
    if components != 1 {
        start.push_attribute(("NumberOfComponents", comps.as_str()));
    }
    start.push_attribute(("format", "binary"));
    x.write_event(Event::Start(start))?;
    {
        let w = x.get_mut();
        {
            let mut header = EncoderWriter::new(&mut *w, &STANDARD);
            header.write_all(&(bytes as u64).to_le_bytes())?;
            header.finish()?;
        }
        let mut body = EncoderWriter::new(&mut *w, &STANDARD);
        fill(&mut body)?;
        body.finish()?;
    }
    x.write_event(Event::End(BytesEnd::new("DataArray")))
}
