//! VTK XML PolyData (`.vtp`, appended raw binary, little endian, UInt64 headers) and ParaView
//! collection (`.pvd`) files, written by hand: the format is a short XML header followed by
//! length-prefixed binary arrays.

use screwdem::DVec3;

/// Data of one point array.
pub enum PointArray<'a> {
    Scalars(&'a [f64]),
    Vectors(&'a [DVec3]),
    Integers(&'a [i64]),
}

/// A named point array.
pub struct Field<'a> {
    pub name: &'a str,
    pub data: PointArray<'a>,
}

/// Binary arrays of the `<AppendedData>` section, each prefixed by its byte count (UInt64).
#[derive(Default)]
struct Appended {
    blobs: Vec<Vec<u8>>,
    offset: usize,
}

impl Appended {
    /// Adds an array and returns its `offset` attribute.
    fn add(&mut self, bytes: Vec<u8>) -> usize {
        let at = self.offset;
        self.offset += 8 + bytes.len();
        self.blobs.push(bytes);
        at
    }

    /// Closes `xml` (which ends just before the appended section) and appends the arrays.
    fn finish(self, mut xml: String) -> Vec<u8> {
        xml.push_str("</Piece>\n</PolyData>\n<AppendedData encoding=\"raw\">\n_");
        let mut out = xml.into_bytes();
        for b in self.blobs {
            out.extend_from_slice(&(b.len() as u64).to_le_bytes());
            out.extend_from_slice(&b);
        }
        out.extend_from_slice(b"\n</AppendedData>\n</VTKFile>\n");
        out
    }
}

/// Serialises points (as vertex cells, so every viewer draws them) with point fields.
pub fn polydata(points: &[DVec3], fields: &[Field]) -> Vec<u8> {
    let n = points.len();
    let mut data = Appended::default();
    let mut xml = header(n, n, 0);
    let at = data.add(vectors(points));
    xml.push_str(&points_element(at));
    xml.push_str("<PointData>\n");
    for f in fields {
        let (ty, comps, bytes) = match &f.data {
            PointArray::Scalars(v) => ("Float64", 1, v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>()),
            PointArray::Vectors(v) => ("Float64", 3, vectors(v)),
            PointArray::Integers(v) => ("Int64", 1, v.iter().flat_map(|x| x.to_le_bytes()).collect()),
        };
        let at = data.add(bytes);
        xml.push_str(&format!(
            "<DataArray type=\"{ty}\" Name=\"{}\" NumberOfComponents=\"{comps}\" format=\"appended\" offset=\"{at}\"/>\n",
            f.name
        ));
    }
    xml.push_str("</PointData>\n");
    xml.push_str(&cells_element("Verts", &mut data, n, 1));
    data.finish(xml)
}

/// The opening of a one-piece PolyData file.
fn header(points: usize, verts: usize, polys: usize) -> String {
    format!(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<PolyData>\n<Piece NumberOfPoints=\"{points}\" NumberOfVerts=\"{verts}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"{polys}\">\n"
    )
}

/// Little-endian f64 triples.
fn vectors(v: &[DVec3]) -> Vec<u8> {
    v.iter().flat_map(|p| [p.x, p.y, p.z]).flat_map(|x| x.to_le_bytes()).collect()
}

fn points_element(at: usize) -> String {
    format!(
        "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"appended\" offset=\"{at}\"/></Points>\n"
    )
}

/// A `<Verts>` or `<Polys>` element of `cells` cells of `size` consecutive points each.
fn cells_element(tag: &str, data: &mut Appended, cells: usize, size: usize) -> String {
    let connectivity = data.add((0..(cells * size) as i64).flat_map(|k| k.to_le_bytes()).collect());
    let offsets = data.add((1..=cells as i64).flat_map(|k| (k * size as i64).to_le_bytes()).collect());
    format!(
        "<{tag}><DataArray type=\"Int64\" Name=\"connectivity\" format=\"appended\" offset=\"{connectivity}\"/><DataArray type=\"Int64\" Name=\"offsets\" format=\"appended\" offset=\"{offsets}\"/></{tag}>\n"
    )
}

/// A ParaView collection listing `(time, relative file name)` frames.
pub fn collection(frames: &[(f64, String)]) -> Vec<u8> {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n<Collection>\n",
    );
    for (t, file) in frames {
        s.push_str(&format!("<DataSet timestep=\"{t:?}\" group=\"\" part=\"0\" file=\"{file}\"/>\n"));
    }
    s.push_str("</Collection>\n</VTKFile>\n");
    s.into_bytes()
}

/// Serialises triangles (each its own three points) as polygons with an integer cell field
/// `wall`.
pub fn mesh_polydata(triangles: &[[DVec3; 3]], wall: &[i64]) -> Vec<u8> {
    let n_cells = triangles.len();
    let mut data = Appended::default();
    let mut xml = header(3 * n_cells, 0, n_cells);
    let points: Vec<DVec3> = triangles.iter().flatten().copied().collect();
    let at = data.add(vectors(&points));
    xml.push_str(&points_element(at));
    let w_at = data.add(wall.iter().flat_map(|x| x.to_le_bytes()).collect());
    xml.push_str(&format!(
        "<CellData Scalars=\"wall\"><DataArray type=\"Int64\" Name=\"wall\" format=\"appended\" offset=\"{w_at}\"/></CellData>\n"
    ));
    xml.push_str(&cells_element("Polys", &mut data, n_cells, 3));
    data.finish(xml)
}
