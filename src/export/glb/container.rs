//! The GLB container (glTF 2.0 §4.4): a JSON chunk and a BIN chunk packed by
//! `gltf::binary::Glb`.

/// Packs a JSON chunk (padded with spaces) and a BIN chunk (padded with zeros) into a
/// GLB container (glTF 2.0 §4.4), written by `gltf::binary::Glb`.
pub fn glb_container(json_chunk: &[u8], bin_chunk: &[u8]) -> Vec<u8> {
    glb(json_chunk, bin_chunk)
        .to_vec()
        .expect("writing to a Vec cannot fail")
}

/// [`glb_container`] in the BIN chunk's own buffer: the header, JSON chunk and BIN chunk
/// header that `Glb` writes in front of the BIN chunk are put in front of it in place,
/// so that a large chunk is not held twice.
pub fn glb_container_owned(json_chunk: &[u8], mut bin_chunk: Vec<u8>) -> Vec<u8> {
    let len = bin_chunk.len();
    let prefix_len = 12 + 8 + json_chunk.len().next_multiple_of(4) + 8;
    let mut prefix = Prefix(Vec::with_capacity(prefix_len), prefix_len);
    glb(json_chunk, &bin_chunk)
        .to_writer(&mut prefix)
        .expect("writing to a Vec cannot fail");
    let prefix = prefix.0;
    bin_chunk.resize(len.next_multiple_of(4) + prefix.len(), 0);
    bin_chunk.copy_within(..len, prefix.len());
    bin_chunk[..prefix.len()].copy_from_slice(&prefix);
    bin_chunk
}

/// The GLB of a JSON and a BIN chunk, both borrowed (`Glb` computes the header's length
/// and pads the chunks itself).
fn glb<'a>(json_chunk: &'a [u8], bin_chunk: &'a [u8]) -> gltf::binary::Glb<'a> {
    gltf::binary::Glb {
        header: gltf::binary::Header {
            magic: *b"glTF",
            version: 2,
            length: 0,
        },
        json: json_chunk.into(),
        bin: Some(bin_chunk.into()),
    }
}

/// A writer that keeps the first `.1` bytes written to it and drops the rest: the part
/// of a GLB before its BIN chunk's content ([`glb_container_owned`]).
struct Prefix(Vec<u8>, usize);

impl std::io::Write for Prefix {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let keep = buf.len().min(self.1 - self.0.len());
        self.0.extend_from_slice(&buf[..keep]);
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::{glb_container, glb_container_owned};

    #[test]
    fn chunks_are_packed_and_padded_as_the_specification_says() {
        // glTF 2.0 §4.4: a 12-byte header (magic, version 2, total length), then each
        // chunk as length, type and data, the JSON padded with spaces and the BIN with
        // zeros to 4 bytes.
        let glb = glb_container(b"{\"a\":1}", &[1, 2, 3, 4, 5]);
        let mut want = Vec::new();
        want.extend(b"glTF");
        want.extend(2u32.to_le_bytes());
        want.extend(44u32.to_le_bytes()); // 12 + (8 + 8) + (8 + 8)
        want.extend(8u32.to_le_bytes());
        want.extend(b"JSON");
        want.extend(b"{\"a\":1} ");
        want.extend(8u32.to_le_bytes());
        want.extend(b"BIN\0");
        want.extend([1, 2, 3, 4, 5, 0, 0, 0]);
        assert_eq!(glb, want);
    }

    #[test]
    fn the_owned_container_is_the_same_bytes() {
        for json_len in 0..6 {
            for bin_len in [0usize, 1, 2, 3, 4, 5, 1000, 1001] {
                let json = vec![b'{'; json_len];
                let bin: Vec<u8> = (0..bin_len).map(|i| (i * 7 % 251) as u8 + 1).collect();
                let glb = glb_container(&json, &bin);
                assert_eq!(
                    glb_container_owned(&json, bin.clone()),
                    glb,
                    "json {json_len}, bin {bin_len}"
                );
                assert_eq!(glb.len() % 4, 0);
                let read = gltf::binary::Glb::from_slice(&glb).unwrap();
                assert_eq!(&read.json[..json_len], json.as_slice());
                assert_eq!(&read.bin.unwrap()[..bin_len], bin.as_slice());
            }
        }
    }
}
