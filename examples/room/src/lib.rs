//! Room.fmu: a room whose heater is run in one of three modes, each an item of an enumeration.

use fmu_export::derive::Continuous;
use fmu_export::{export_fmu, FmuEnum, FmuModel};
use serde::{Deserialize, Serialize};

/// How the heater is run
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, FmuEnum)]
pub enum Mode {
    /// Never on
    Off,
    /// On all the time
    Boost,
    /// On at or below t_set - band/2, off at or above t_set + band/2
    Thermostat,
}

/// What the heater does
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, FmuEnum)]
pub enum Heater {
    /// Not heating
    Idle = 10,
    /// Heating at full power
    Heating = 20,
}

/// A room of heat capacity c, warmed by a heater of power p_heat while it heats and losing
/// g (T - t_out) through its walls: c der(T) = p_heat [heater = Heating] - g (T - t_out).
#[derive(Clone, Debug, Serialize, Deserialize, FmuModel)]
#[fmu(stop_time = 6000.0, step_size = 10.0, event_indicators = 1)]
pub struct Room {
    /// Room temperature
    #[variable(causality = output, state, unit = "K", display_unit = "degC", start = 288.15, name = "T")]
    temperature: f64,
    /// What the heater does
    #[variable(causality = output, variability = discrete, initial = exact, start = Heater::Idle)]
    heater: Heater,
    /// How the heater is run
    #[variable(causality = parameter, start = Mode::Thermostat)]
    mode: Mode,
    /// Heater power
    #[variable(causality = parameter, unit = "kW", min = 0.0, start = 2.0)]
    p_heat: f64,
    /// Heat capacity of the room
    #[variable(causality = parameter, unit = "kJ/K", min = 0.0, min_exclusive, start = 500.0)]
    c: f64,
    /// Thermal conductance of the walls
    #[variable(causality = parameter, unit = "W/K", min = 0.0, start = 50.0)]
    g: f64,
    /// Outside temperature
    #[variable(causality = parameter, unit = "K", display_unit = "degC", start = 273.15)]
    t_out: f64,
    /// Set point of the thermostat
    #[variable(causality = parameter, unit = "K", display_unit = "degC", start = 293.15)]
    t_set: f64,
    /// Width of the thermostat's hysteresis
    #[variable(causality = parameter, unit = "K", min = 0.0, min_exclusive, start = 1.0)]
    band: f64,
}

impl Room {
    /// What the heater should do now.
    fn wanted(&self) -> Heater {
        let (on, off) = (self.t_set - self.band / 2.0, self.t_set + self.band / 2.0);
        match (self.mode, self.heater) {
            (Mode::Off, _) => Heater::Idle,
            (Mode::Boost, _) => Heater::Heating,
            (Mode::Thermostat, Heater::Heating) if self.temperature >= off => Heater::Idle,
            (Mode::Thermostat, Heater::Idle) if self.temperature <= on => Heater::Heating,
            (Mode::Thermostat, now) => now,
        }
    }
}

impl Continuous for Room {
    fn derivatives(&self, der: &mut [f64]) {
        let heat = if self.heater == Heater::Heating {
            self.p_heat * 1e3
        } else {
            0.0
        };
        der[0] = (heat - self.g * (self.temperature - self.t_out)) / (self.c * 1e3);
    }

    fn event_indicators(&self, z: &mut [f64]) {
        z[0] = match (self.mode, self.heater) {
            (Mode::Thermostat, Heater::Heating) => self.t_set + self.band / 2.0 - self.temperature,
            (Mode::Thermostat, Heater::Idle) => self.temperature - (self.t_set - self.band / 2.0),
            _ => 1.0,
        };
    }

    fn on_event(&mut self, _time: f64) -> bool {
        let wanted = self.wanted();
        let changed = wanted != self.heater;
        self.heater = wanted;
        changed
    }
}

export_fmu!(Room);
