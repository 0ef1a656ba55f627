//! A ParaView time series: the VTK XML `Collection` file (`.pvd`) that lists one data
//! file per time step, so that ParaView opens the whole series at once and shows the
//! physical time in its time controls.
//!
//! ```xml
//! <VTKFile type="Collection" version="0.1" byte_order="LittleEndian">
//!  <Collection>
//!   <DataSet timestep="1.5e-9" group="" part="0" file="snapshots/E_000010.vtu"/>
//!  </Collection>
//! </VTKFile>
//! ```
//!
//! Times are written in Rust's shortest round-trip form, so they read back exactly.

use crate::error::Result;
use crate::io::atomic::write_atomic_with;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};
use quick_xml::Writer;
use std::io::Write;
use std::path::Path;

/// Writes the time series `path` listing `entries` (time in seconds, data file
/// relative to the folder of `path`), atomically.
pub fn write_pvd(path: &Path, entries: &[(f64, String)]) -> Result<()> {
    write_atomic_with(path, |w| {
        let mut x = Writer::new_with_indent(w, b' ', 1);
        x.write_event(Event::Decl(BytesDecl::new("1.0", None, None)))?;
        x.write_event(Event::Start(BytesStart::new("VTKFile").with_attributes([
            ("type", "Collection"),
            ("version", "0.1"),
            ("byte_order", "LittleEndian"),
        ])))?;
        x.write_event(Event::Start(BytesStart::new("Collection")))?;
        for (t, file) in entries {
            let time = format!("{t:e}");
            x.write_event(Event::Empty(BytesStart::new("DataSet").with_attributes([
                ("timestep", time.as_str()),
                ("group", ""),
                ("part", "0"),
                ("file", file.as_str()),
            ])))?;
        }
        x.write_event(Event::End(BytesEnd::new("Collection")))?;
        x.write_event(Event::End(BytesEnd::new("VTKFile")))?;
        x.get_mut().write_all(b"\n")
    })
}
