//! The harness of the `rtde_codec` fuzz target (`fuzz/fuzz_targets/rtde_codec.rs`), shared with
//! its regression test (`runtime/ur/tests/it/fuzz_regressions.rs`), and the generator of its seed
//! corpus (`fuzz/seeds/rtde_codec/`). Not part of the driver's API; see docs/fuzzing.md.
//!
//! Input layout: byte 0 is the chunk size (`1 + (byte & 0x3f)`) in which the rest, a byte
//! stream, is fed to the [`Framer`]; the stream is framed once in chunks and once whole.
//!
//! Every framed package is decoded as a [`Request`] and as a [`Reply`], in both protocol
//! versions. Whatever decodes must encode again, and decode→encode→decode must be stable (the
//! same package, the same bytes), except a setup request whose names decoded lossily (a
//! non-ASCII byte as U+FFFD), which must be refused by the encoder as not ASCII. Data packages are decoded against the recipe of the last
//! setup reply in the stream (every data type once if there is none), and their values must
//! encode to the same bytes. Any failed property panics.

use std::fmt::Debug;

use super::codec::{
    encode_input_data_into, split_output_data, CodecError, ControllerVersion, DataType, FieldType, Framer,
    ProtocolVersion, RawPackage, Recipe, Reply, Request, TextMessage, Value, HEADER_SIZE,
};

const VERSIONS: [ProtocolVersion; 2] = [ProtocolVersion::V1, ProtocolVersion::V2];

/// Runs one fuzz input; panics if a property fails.
pub fn rtde_codec(data: &[u8]) {
    let Some((&mode, stream)) = data.split_first() else {
        return;
    };
    let chunk = 1 + usize::from(mode & 0x3f);
    let (packages, end) = frame_stream(stream, chunk);
    assert_eq!(frame_stream(stream, stream.len().max(1)), (packages.clone(), end.clone()), "chunking");
    let consumed: Vec<u8> =
        packages.iter().flat_map(|p| p.to_bytes().expect("a framed package frames again")).collect();
    assert_eq!(stream.get(..consumed.len()), Some(consumed.as_slice()), "framing round trip");
    if end.is_ok() {
        // The framer stopped for want of bytes: what is left is less than one whole package.
        let rest = &stream[consumed.len()..];
        assert!(rest.len() < declared_size(rest).max(HEADER_SIZE), "a whole package left unframed");
    }
    let mut recipes = [default_recipe(), default_recipe()];
    for raw in &packages {
        for version in VERSIONS {
            if let Ok(request) = Request::decode(version, raw) {
                if lossy_names(&request) {
                    // A setup request's non-ASCII name byte decodes as U+FFFD (so the server can
                    // answer NOT_FOUND for it); such a request cannot be sent again.
                    let e = request.encode(version).expect_err("a name with U+FFFD encodes");
                    assert!(matches!(e, CodecError::NotAscii { package: 'O' | 'I', what: "names" }), "{e}");
                } else {
                    round_trip(&request, |p| p.encode(version), |raw| Request::decode(version, raw));
                }
                assert_eq!(request.kind(), raw.kind);
                if let Request::Data { recipe_id, payload } = &request {
                    let input = Recipe { id: *recipe_id, ..recipes[1].clone() };
                    if let Some((values, bytes)) = data_round_trip(&input, payload) {
                        // The client's send path: the package built in place from the values.
                        let mut out = Vec::new();
                        let built =
                            encode_input_data_into(&mut out, *recipe_id, |o| input.encode_into(&values, o));
                        let whole = Request::Data { recipe_id: *recipe_id, payload: bytes }.encode(version);
                        assert_eq!(built.map(|()| out), whole, "input data package from its values");
                    }
                }
            }
            if let Ok(reply) = Reply::decode(version, raw) {
                round_trip(&reply, |p| p.encode(version), |raw| Reply::decode(version, raw));
                assert_eq!(reply.kind(), raw.kind);
                match &reply {
                    Reply::SetupOutputs { recipe_id, types } => {
                        recipes[0] = recipe(recipe_id.unwrap_or(0), types).unwrap_or_else(default_recipe)
                    }
                    Reply::SetupInputs { recipe_id, types } => {
                        recipes[1] = recipe(*recipe_id, types).unwrap_or_else(default_recipe)
                    }
                    Reply::Data { recipe_id, payload } => {
                        let split = split_output_data(version, &raw.payload);
                        assert_eq!(split, Ok((*recipe_id, payload.as_slice())), "split_output_data");
                        data_round_trip(&recipes[0], payload);
                    }
                    _ => {}
                }
            }
        }
    }
}

/// True for a setup request with a name that decoded lossily (a U+FFFD for a non-ASCII byte).
fn lossy_names(request: &Request) -> bool {
    match request {
        Request::SetupOutputs { names, .. } | Request::SetupInputs { names } => {
            names.iter().any(|n| n.contains(char::REPLACEMENT_CHARACTER))
        }
        _ => false,
    }
}

/// The packages of `stream` fed to a framer `chunk` bytes at a time, and how the stream ended:
/// `Ok(())` when the framer wants more bytes, or its error, which it must then repeat.
fn frame_stream(stream: &[u8], chunk: usize) -> (Vec<RawPackage>, Result<(), CodecError>) {
    let mut framer = Framer::new();
    let mut packages = Vec::new();
    let mut payload = Vec::new();
    for piece in stream.chunks(chunk) {
        framer.push(piece);
        loop {
            match framer.next_package() {
                Ok(Some(p)) => packages.push(p),
                Ok(None) => break,
                Err(e) => {
                    assert_eq!(framer.next_package_into(&mut payload), Err(e.clone()), "the error repeats");
                    return (packages, Err(e));
                }
            }
        }
    }
    (packages, Ok(()))
}

/// The size field of the package at the front of `rest` (0 if the header is incomplete).
fn declared_size(rest: &[u8]) -> usize {
    rest.first_chunk::<2>().map_or(0, |s| usize::from(u16::from_be_bytes(*s)))
}

/// Encodes `p1`, frames the bytes, decodes them again and checks that the result is the same
/// package and encodes to the same bytes; returns the bytes.
fn round_trip<P: Debug>(
    p1: &P,
    encode: impl Fn(&P) -> Result<Vec<u8>, CodecError>,
    decode: impl Fn(&RawPackage) -> Result<P, CodecError>,
) -> Vec<u8> {
    let b1 = encode(p1).unwrap_or_else(|e| panic!("{p1:?} decoded but does not encode: {e}"));
    let mut framer = Framer::new();
    framer.push(&b1);
    let raw = framer.next_package().expect("encoded bytes frame").expect("one whole package");
    assert_eq!(framer.buffered(), 0, "{p1:?} encodes to more than one package");
    let p2 = decode(&raw).unwrap_or_else(|e| panic!("{p1:?} encoded but does not decode: {e}"));
    // Debug, not PartialEq: a NaN frequency or value is the same package.
    assert_eq!(format!("{p1:?}"), format!("{p2:?}"), "decode→encode→decode");
    assert_eq!(encode(&p2).ok(), Some(b1.clone()), "encode→decode→encode");
    b1
}

/// Decodes a data payload with `recipe`; decoded values must encode to the same bytes (a BOOL
/// byte other than 0 and 1 comes back as 1: any non-zero byte is true), decode→encode→decode
/// must be stable, and the buffer-reusing forms must agree with the allocating ones. Returns the
/// values and their bytes.
fn data_round_trip(recipe: &Recipe, payload: &[u8]) -> Option<(Vec<Value>, Vec<u8>)> {
    let decoded = recipe.decode(payload);
    let mut values = vec![Value::Bool(true)];
    let into = recipe.decode_into(payload, &mut values);
    assert_eq!(decoded.as_ref().map(|_| ()), into.as_ref().map(|_| ()), "decode and decode_into");
    match decoded {
        Ok(decoded) => {
            assert_eq!(decoded.len(), recipe.fields.len());
            let bytes = recipe.encode(&decoded).expect("decoded values encode");
            assert_eq!(bytes.len(), payload.len());
            let mut offset = 0;
            for (name, t) in &recipe.fields {
                let (ours, theirs) = (&bytes[offset..offset + t.size()], &payload[offset..offset + t.size()]);
                match t {
                    DataType::Bool => assert_eq!(ours, [u8::from(theirs[0] != 0)], "field {name}"),
                    _ => assert_eq!(ours, theirs, "field {name}: values encode to their bytes"),
                }
                offset += t.size();
            }
            let again = recipe.decode(&bytes).expect("encoded values decode");
            assert_eq!(format!("{again:?}"), format!("{decoded:?}"), "decode→encode→decode");
            let mut out = vec![0xAA];
            recipe.encode_into(&values, &mut out).expect("decode_into's values encode");
            assert_eq!(&out[1..], bytes.as_slice(), "encode_into appends what encode returns");
            Some((decoded, bytes))
        }
        Err(e) => {
            assert!(values.is_empty(), "decode_into leaves no partial values");
            let expected = recipe.payload_len();
            assert_eq!(e, CodecError::DataLength { recipe_id: recipe.id, expected, got: payload.len() });
            None
        }
    }
}

/// The recipe of a setup reply whose every field has a type, as the client builds it.
fn recipe(id: u8, types: &[FieldType]) -> Option<Recipe> {
    let fields = types
        .iter()
        .enumerate()
        .map(|(i, t)| match t {
            FieldType::Type(t) => Some((format!("field{i}"), *t)),
            FieldType::NotFound | FieldType::InUse => None,
        })
        .collect::<Option<Vec<_>>>()?;
    Some(Recipe { id, fields })
}

/// Every data type once, in [`DataType::ALL`] order (146 payload bytes).
fn default_recipe() -> Recipe {
    Recipe { id: 1, fields: DataType::ALL.iter().map(|t| (t.name().to_lowercase(), *t)).collect() }
}

/// The seed corpus: `(file name, input)`, each a mode byte and a stream of packages produced by
/// the codec's own encoders (a client's requests and a controller's replies, in each version).
pub fn seeds() -> Vec<(String, Vec<u8>)> {
    let mut seeds = Vec::new();
    for version in VERSIONS {
        let v = version.number();
        let values = default_recipe().fields.iter().map(|(_, t)| sample(*t)).collect::<Vec<_>>();
        let data = default_recipe().encode(&values).expect("sample values fit their recipe");
        let text = TextMessage {
            level: super::codec::level::WARNING,
            message: "speed scaling below 1".into(),
            source: if version == ProtocolVersion::V2 { "RTDE".into() } else { String::new() },
        };
        let requests = [
            Request::RequestProtocolVersion { version: v },
            Request::GetUrcontrolVersion,
            Request::SetupOutputs {
                frequency: (version == ProtocolVersion::V2).then_some(500.0),
                names: ["timestamp", "actual_TCP_force", "robot_mode", "output_int_register_24"]
                    .map(String::from)
                    .to_vec(),
            },
            Request::SetupInputs {
                names: ["input_double_register_24", "input_int_register_24"].map(String::from).to_vec(),
            },
            Request::Start,
            Request::Data { recipe_id: 1, payload: data.clone() },
            Request::Text(text.clone()),
            Request::Pause,
        ];
        let types = |ts: &[DataType]| ts.iter().map(|t| FieldType::Type(*t)).collect::<Vec<_>>();
        let replies = [
            Reply::ProtocolVersion { accepted: true },
            Reply::UrcontrolVersion(ControllerVersion { major: 5, minor: 11, bugfix: 4, build: 1 }),
            Reply::SetupOutputs {
                recipe_id: (version == ProtocolVersion::V2).then_some(1),
                types: types(&DataType::ALL),
            },
            Reply::SetupInputs { recipe_id: 2, types: vec![FieldType::InUse, FieldType::NotFound] },
            Reply::Start { accepted: true },
            Reply::Data { recipe_id: (version == ProtocolVersion::V2).then_some(1), payload: data },
            Reply::Text(text),
            Reply::Pause { accepted: false },
        ];
        let stream = |bytes: Vec<Vec<u8>>| bytes.concat();
        let requests = stream(requests.iter().map(|r| r.encode(version).expect("seed encodes")).collect());
        let replies = stream(replies.iter().map(|r| r.encode(version).expect("seed encodes")).collect());
        seeds.push((format!("requests_v{v}.bin"), [&[0x3f][..], &requests].concat()));
        seeds.push((format!("replies_v{v}.bin"), [&[0x00][..], &replies].concat()));
    }
    seeds
}

/// A value of type `t` whose bytes are not all alike.
fn sample(t: DataType) -> Value {
    match t {
        DataType::Bool => Value::Bool(true),
        DataType::Uint8 => Value::Uint8(7),
        DataType::Uint32 => Value::Uint32(0x0102_0304),
        DataType::Uint64 => Value::Uint64(u64::MAX - 1),
        DataType::Int32 => Value::Int32(-7),
        DataType::Double => Value::Double(-1.5e-3),
        DataType::Vector3d => Value::Vector3d([0.5, -0.2, 0.25]),
        DataType::Vector6d => Value::Vector6d([0.55, -0.2, 0.2, 0.0, 3.0, f64::NAN]),
        DataType::Vector6Int32 => Value::Vector6Int32([-1, 0, 1, 2, i32::MIN, i32::MAX]),
        DataType::Vector6Uint32 => Value::Vector6Uint32([0, 1, 2, 3, 4, u32::MAX]),
    }
}

/// Every file directly in each of `dirs`, sorted by path, with its bytes; a missing directory
/// has none. The regression tests of every fuzz target read their committed inputs with it.
pub fn inputs(dirs: &[std::path::PathBuf]) -> Vec<(std::path::PathBuf, Vec<u8>)> {
    let mut files: Vec<std::path::PathBuf> = dirs
        .iter()
        .filter_map(|d| std::fs::read_dir(d).ok())
        .flatten()
        .map(|e| e.expect("a readable directory entry").path())
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    files.into_iter().map(|p| (p.clone(), std::fs::read(&p).expect("a readable input"))).collect()
}
