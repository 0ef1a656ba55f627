//! Files: atomic writes, CSV tables, particle files, `.npy`/`.npz` arrays, VTK snapshots and
//! ParaView time series, operator exports.

mod atomic;
mod complex_npy;
mod csv_table;
mod field_output;
mod mtx;
mod npy;
mod npy_header;
mod npz;
mod output_target;
mod particles_file;
mod petsc;
mod staged_folder;
mod text_file;
mod vtk_points;
mod vtk_series;
mod zip;

pub use atomic::{write_atomic, write_atomic_with, write_dir_atomic};
pub use complex_npy::write_npy_c128;
pub use csv_table::{
    csv_reader, csv_reader_builder, csv_text, csv_write_error, csv_writer, deserialize_record,
    write_csv_atomic, CsvLines,
};
pub use field_output::{write_coordinates_npy, write_field_npy};
pub use mtx::{read_matrix_market, write_matrix_market};
pub use npy::{
    npy_bytes_byte_string, npy_bytes_f64, npy_bytes_i32, npy_bytes_i64, npy_bytes_u32, parse_npy,
    read_npy, read_npy_f64, write_npy_f64, NpyArray, NpyData,
};
pub use npy_header::NpyDtype;
pub use npz::write_scipy_csr_npz;
pub use output_target::{check_not_input, check_output_file, is_inside, same_file};
pub use particles_file::{read_particles, write_particles_csv};
pub use petsc::{
    check_petsc_counts, write_petsc_matrix, write_petsc_vector, PetscIndex, PETSC_MAT_CLASSID,
    PETSC_VEC_CLASSID,
};
pub use staged_folder::{StagedFolder, STAGE_MARKER};
pub use text_file::{read_text_file, MAX_TEXT_BYTES};
pub use vtk_points::write_vtu_points;
pub use vtk_series::write_pvd;
