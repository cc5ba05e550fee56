//! The controller's I/O as RTDE input packages set it and output packages report it, without
//! sockets: the standard, configurable and tool digital outputs under their masks, the speed
//! slider, the standard analog outputs and the input bit registers (docs/rtde.md §5). The
//! general-purpose int and double registers are the world's (the program reads them).

use crate::rtde::codec::{input_type, Value};

/// The groups of input fields that take effect together once a package is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Group {
    /// `standard_digital_output(_mask)`.
    StandardDigital,
    /// `configurable_digital_output(_mask)`.
    ConfigurableDigital,
    /// `tool_digital_output(_mask)`.
    ToolDigital,
    /// `speed_slider_mask`, `speed_slider_fraction`.
    SpeedSlider,
    /// `standard_analog_output_mask`, `_type`, `_0`, `_1`.
    Analog,
    /// The input bit registers (written at once, nothing to apply).
    Bits,
}

impl Group {
    fn bit(self) -> u8 {
        1 << self as u8
    }
}

/// The digital output groups: mask field, value field, group, first bit in
/// `actual_digital_output_bits`, outputs in the group.
const DIGITAL: [(&str, &str, Group, u32, u32); 3] = [
    ("standard_digital_output_mask", "standard_digital_output", Group::StandardDigital, 0, 8),
    ("configurable_digital_output_mask", "configurable_digital_output", Group::ConfigurableDigital, 8, 8),
    ("tool_digital_output_mask", "tool_digital_output", Group::ToolDigital, 16, 2),
];

/// Which groups a package touched.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(super) struct Touched(u8);

impl Touched {
    /// Marks `group`.
    pub(super) fn add(&mut self, group: Group) {
        self.0 |= group.bit();
    }

    fn has(self, group: Group) -> bool {
        self.0 & group.bit() != 0
    }
}

/// Full scale of a standard analog output in voltage mode, V (0–10 V).
const ANALOG_VOLTS: f64 = 10.0;
/// A standard analog output in current mode, A: 4–20 mA.
const ANALOG_AMPS: (f64, f64) = (0.004, 0.020);

/// The I/O state: the input fields as last received (inputs retain their value) and the
/// outputs they set.
#[derive(Debug, Clone, Default)]
pub(super) struct Io {
    /// `actual_digital_output_bits`: bits 0–7 standard, 8–15 configurable, 16–17 tool.
    digital_out: u64,
    /// The masks and values last received, in [`DIGITAL`] order.
    digital_mask: [u8; 3],
    digital_value: [u8; 3],
    slider_mask: u32,
    slider_fraction: f64,
    /// `target_speed_fraction`.
    speed_slider: f64,
    analog_mask: u8,
    analog_type: u8,
    analog_ratio: [f64; 2],
    /// `standard_analog_output0/1`, A or V.
    analog_out: [f64; 2],
    /// Output domains of the two analog outputs, bit i = output i (0 current, 1 voltage).
    analog_out_types: u8,
    /// Input bit registers 0–127 (0–63 through `input_bit_registers*_to_*`, 64–127 one each).
    bits: u128,
}

/// Index of a single input bit register, `input_bit_register_64` … `_127`.
fn bit_register(name: &str) -> Option<u32> {
    name.strip_prefix("input_bit_register_")?.parse().ok().filter(|i| (64..128).contains(i))
}

impl Io {
    /// Every output off, the speed slider at 100 %, the analog outputs in current mode at 4 mA.
    pub(super) fn new() -> Self {
        Self { speed_slider: 1.0, slider_fraction: 1.0, analog_out: [ANALOG_AMPS.0; 2], ..Self::default() }
    }

    /// Whether input field `name` is I/O this module takes (the one list is [`Io::write`]).
    /// `external_force_torque` is not taken: it acts only under `ft_rtde_input_enable`, which
    /// no program here calls.
    pub(super) fn takes(name: &str) -> bool {
        input_type(name).is_some_and(|t| Self::new().write(name, Value::zero(t)).is_some())
    }

    /// Stores input field `name`; returns the group to apply once the package is written, or
    /// `None` when `name` is not an I/O field of this type.
    pub(super) fn write(&mut self, name: &str, value: Value) -> Option<Group> {
        if let Value::Uint8(v) = value {
            for (k, (mask, field, group, ..)) in DIGITAL.iter().enumerate() {
                if name == *mask || name == *field {
                    let slot =
                        if name == *mask { &mut self.digital_mask[k] } else { &mut self.digital_value[k] };
                    *slot = v;
                    return Some(*group);
                }
            }
        }
        match (name, value) {
            ("speed_slider_mask", Value::Uint32(v)) => {
                self.slider_mask = v;
                Some(Group::SpeedSlider)
            }
            ("speed_slider_fraction", Value::Double(v)) => {
                self.slider_fraction = v;
                Some(Group::SpeedSlider)
            }
            ("standard_analog_output_mask", Value::Uint8(v)) => {
                self.analog_mask = v;
                Some(Group::Analog)
            }
            ("standard_analog_output_type", Value::Uint8(v)) => {
                self.analog_type = v;
                Some(Group::Analog)
            }
            ("standard_analog_output_0", Value::Double(v)) => {
                self.analog_ratio[0] = v;
                Some(Group::Analog)
            }
            ("standard_analog_output_1", Value::Double(v)) => {
                self.analog_ratio[1] = v;
                Some(Group::Analog)
            }
            ("input_bit_registers0_to_31", Value::Uint32(v)) => {
                self.bits = (self.bits & !0xffff_ffff) | u128::from(v);
                Some(Group::Bits)
            }
            ("input_bit_registers32_to_63", Value::Uint32(v)) => {
                self.bits = (self.bits & !(0xffff_ffff << 32)) | (u128::from(v) << 32);
                Some(Group::Bits)
            }
            (_, Value::Bool(v)) => {
                let i = bit_register(name)?;
                self.bits = (self.bits & !(1 << i)) | (u128::from(v) << i);
                Some(Group::Bits)
            }
            _ => None,
        }
    }

    /// Applies the groups a package touched: each digital group sets the outputs its mask
    /// selects; the speed slider takes the fraction when bit 0 of its mask is set; each analog
    /// output whose mask bit is set takes its type and ratio. A fraction or ratio outside
    /// [0, 1] is not applied: the answer is the line saying so.
    pub(super) fn apply(&mut self, touched: Touched) -> Option<String> {
        for (k, (.., group, shift, outputs)) in DIGITAL.iter().enumerate() {
            if touched.has(*group) {
                let width = (1u64 << outputs) - 1;
                let mask = (u64::from(self.digital_mask[k]) & width) << shift;
                let value = (u64::from(self.digital_value[k]) & width) << shift;
                self.digital_out = (self.digital_out & !mask) | (value & mask);
            }
        }
        let unit = |v: f64| (0.0..=1.0).contains(&v);
        let mut refused = None;
        if touched.has(Group::SpeedSlider) && self.slider_mask & 1 == 1 {
            if unit(self.slider_fraction) {
                self.speed_slider = self.slider_fraction;
            } else {
                refused = Some(format!(
                    "speed_slider_fraction {} is outside [0, 1]: the speed slider stays at {}",
                    self.slider_fraction, self.speed_slider
                ));
            }
        }
        if touched.has(Group::Analog) {
            for i in 0..2 {
                if self.analog_mask & (1 << i) == 0 {
                    continue;
                }
                let ratio = self.analog_ratio[i];
                if !unit(ratio) {
                    refused = Some(format!(
                        "standard_analog_output_{i} {ratio} is outside [0, 1]: analog output {i} stays at {}",
                        self.analog_out[i]
                    ));
                    continue;
                }
                let voltage = self.analog_type & (1 << i) != 0;
                self.analog_out_types = (self.analog_out_types & !(1 << i)) | (u8::from(voltage) << i);
                self.analog_out[i] = if voltage {
                    ANALOG_VOLTS * ratio
                } else {
                    ANALOG_AMPS.0 + (ANALOG_AMPS.1 - ANALOG_AMPS.0) * ratio
                };
            }
        }
        refused
    }

    /// The value of output field `name` when it is I/O state or a retained I/O input.
    pub(super) fn output(&self, name: &str) -> Option<Value> {
        for (k, (mask, field, ..)) in DIGITAL.iter().enumerate() {
            if name == *mask {
                return Some(Value::Uint8(self.digital_mask[k]));
            }
            if name == *field {
                return Some(Value::Uint8(self.digital_value[k]));
            }
        }
        Some(match name {
            "actual_digital_output_bits" => Value::Uint64(self.digital_out),
            "actual_configurable_digital_output_bits" => Value::Uint64((self.digital_out >> 8) & 0xff),
            "target_speed_fraction" => Value::Double(self.speed_slider),
            "standard_analog_output0" => Value::Double(self.analog_out[0]),
            "standard_analog_output1" => Value::Double(self.analog_out[1]),
            "analog_io_types" => Value::Uint32(u32::from(self.analog_out_types) << 2),
            "input_bit_registers0_to_31" => Value::Uint32((self.bits & 0xffff_ffff) as u32),
            "input_bit_registers32_to_63" => Value::Uint32(((self.bits >> 32) & 0xffff_ffff) as u32),
            "speed_slider_mask" => Value::Uint32(self.slider_mask),
            "speed_slider_fraction" => Value::Double(self.slider_fraction),
            "standard_analog_output_mask" => Value::Uint8(self.analog_mask),
            "standard_analog_output_type" => Value::Uint8(self.analog_type),
            "standard_analog_output_0" => Value::Double(self.analog_ratio[0]),
            "standard_analog_output_1" => Value::Double(self.analog_ratio[1]),
            _ => Value::Bool(self.bits & (1 << bit_register(name)?) != 0),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Writes one package of `fields` and applies it.
    fn package(io: &mut Io, fields: &[(&str, Value)]) -> Option<String> {
        let mut touched = Touched::default();
        for (name, value) in fields {
            touched.add(io.write(name, *value).unwrap());
        }
        io.apply(touched)
    }

    fn digital(io: &Io) -> u64 {
        match io.output("actual_digital_output_bits") {
            Some(Value::Uint64(v)) => v,
            v => panic!("{v:?}"),
        }
    }

    #[test]
    fn digital_outputs_follow_their_masks() {
        let mut io = Io::new();
        // ur_rtde's setStandardDigitalOut(7, true): mask and value 1 << 7.
        package(
            &mut io,
            &[
                ("standard_digital_output_mask", Value::Uint8(0x80)),
                ("standard_digital_output", Value::Uint8(0x80)),
            ],
        );
        assert_eq!(digital(&io), 0x80);
        // The value first, then the mask, in one package: only the masked bit changes.
        package(
            &mut io,
            &[
                ("standard_digital_output", Value::Uint8(0x01)),
                ("standard_digital_output_mask", Value::Uint8(0x01)),
            ],
        );
        assert_eq!(digital(&io), 0x81);
        package(
            &mut io,
            &[
                ("configurable_digital_output_mask", Value::Uint8(0x03)),
                ("configurable_digital_output", Value::Uint8(0x02)),
            ],
        );
        // Tool outputs are two bits; the reserved bits of the mask do nothing.
        package(
            &mut io,
            &[("tool_digital_output_mask", Value::Uint8(0xff)), ("tool_digital_output", Value::Uint8(0xff))],
        );
        assert_eq!(digital(&io), 0x81 | 0x02 << 8 | 0x03 << 16);
        assert_eq!(io.output("actual_configurable_digital_output_bits"), Some(Value::Uint64(0x02)));
        // Switching standard output 7 off leaves the others.
        package(
            &mut io,
            &[
                ("standard_digital_output_mask", Value::Uint8(0x80)),
                ("standard_digital_output", Value::Uint8(0)),
            ],
        );
        assert_eq!(digital(&io), 0x01 | 0x02 << 8 | 0x03 << 16);
        assert_eq!(io.output("standard_digital_output_mask"), Some(Value::Uint8(0x80)));
    }

    #[test]
    fn the_speed_slider_takes_the_fraction_under_its_mask() {
        let mut io = Io::new();
        assert_eq!(io.output("target_speed_fraction"), Some(Value::Double(1.0)));
        package(
            &mut io,
            &[("speed_slider_mask", Value::Uint32(0)), ("speed_slider_fraction", Value::Double(0.3))],
        );
        assert_eq!(io.output("target_speed_fraction"), Some(Value::Double(1.0)));
        package(
            &mut io,
            &[("speed_slider_mask", Value::Uint32(1)), ("speed_slider_fraction", Value::Double(0.3))],
        );
        assert_eq!(io.output("target_speed_fraction"), Some(Value::Double(0.3)));
        let refused = package(
            &mut io,
            &[("speed_slider_mask", Value::Uint32(1)), ("speed_slider_fraction", Value::Double(1.5))],
        );
        assert_eq!(
            refused.as_deref(),
            Some("speed_slider_fraction 1.5 is outside [0, 1]: the speed slider stays at 0.3")
        );
        assert_eq!(io.output("target_speed_fraction"), Some(Value::Double(0.3)));
        assert!(package(
            &mut io,
            &[("speed_slider_mask", Value::Uint32(1)), ("speed_slider_fraction", Value::Double(f64::NAN))]
        )
        .is_some());
    }

    #[test]
    fn analog_outputs_take_type_and_ratio_under_their_mask() {
        let mut io = Io::new();
        // Output 1 in voltage mode at a quarter scale; output 0 is not in the mask.
        package(
            &mut io,
            &[
                ("standard_analog_output_mask", Value::Uint8(0b10)),
                ("standard_analog_output_type", Value::Uint8(0b10)),
                ("standard_analog_output_0", Value::Double(0.9)),
                ("standard_analog_output_1", Value::Double(0.25)),
            ],
        );
        assert_eq!(io.output("standard_analog_output0"), Some(Value::Double(0.004)));
        assert_eq!(io.output("standard_analog_output1"), Some(Value::Double(2.5)));
        assert_eq!(io.output("analog_io_types"), Some(Value::Uint32(0b1000)));
        // Current mode, half scale: 12 mA.
        package(
            &mut io,
            &[
                ("standard_analog_output_mask", Value::Uint8(0b01)),
                ("standard_analog_output_type", Value::Uint8(0)),
                ("standard_analog_output_0", Value::Double(0.5)),
            ],
        );
        assert_eq!(io.output("standard_analog_output0"), Some(Value::Double(0.012)));
        let refused = package(
            &mut io,
            &[
                ("standard_analog_output_mask", Value::Uint8(0b01)),
                ("standard_analog_output_0", Value::Double(-0.1)),
            ],
        );
        assert!(refused.is_some_and(|r| r.starts_with("standard_analog_output_0 -0.1 is outside [0, 1]")));
        assert_eq!(io.output("standard_analog_output0"), Some(Value::Double(0.012)));
    }

    #[test]
    fn input_bit_registers_read_back() {
        let mut io = Io::new();
        package(
            &mut io,
            &[
                ("input_bit_registers32_to_63", Value::Uint32(0x8000_0001)),
                ("input_bit_register_64", Value::Bool(true)),
            ],
        );
        package(
            &mut io,
            &[("input_bit_register_127", Value::Bool(true)), ("input_bit_register_64", Value::Bool(false))],
        );
        assert_eq!(io.output("input_bit_registers0_to_31"), Some(Value::Uint32(0)));
        assert_eq!(io.output("input_bit_registers32_to_63"), Some(Value::Uint32(0x8000_0001)));
        assert_eq!(io.output("input_bit_register_64"), Some(Value::Bool(false)));
        assert_eq!(io.output("input_bit_register_127"), Some(Value::Bool(true)));
        assert_eq!(io.output("input_bit_register_63"), None);
        assert!(Io::takes("input_bit_register_100") && !Io::takes("external_force_torque"));
        assert_eq!(io.write("input_bit_register_12", Value::Bool(true)), None);
    }
}
