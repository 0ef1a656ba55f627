//! Reading `domain.particles`: a file name or a table of file names, with an error
//! that says so (serde's untagged enums only say that no variant matched).

use super::particle_files::ParticleFiles;
use serde::de::{self, MapAccess, Visitor};
use std::collections::BTreeMap;
use std::fmt;
use std::path::PathBuf;

/// Visitor of [`ParticleFiles`].
pub struct ParticleFilesVisitor;

impl<'de> Visitor<'de> for ParticleFilesVisitor {
    type Value = ParticleFiles;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(
            "a file name (every component on one set) or a table of file names per field \
             set or component, e.g. { E = \"e.csv\", H = \"h.csv\" }",
        )
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<ParticleFiles, E> {
        Ok(ParticleFiles::One(PathBuf::from(v)))
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<ParticleFiles, A::Error> {
        let mut files = BTreeMap::new();
        while let Some(key) = map.next_key::<String>()? {
            let file: String = map
                .next_value()
                .map_err(|e| de::Error::custom(format!("`{key}`: expected a file name ({e})")))?;
            if files.insert(key.clone(), PathBuf::from(file)).is_some() {
                return Err(de::Error::custom(format!("`{key}` is given twice")));
            }
        }
        Ok(ParticleFiles::PerSet(files))
    }
}
