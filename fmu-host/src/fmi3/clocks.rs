//! FMI 3.0 clocks: their activation (fmi3GetClock, fmi3SetClock) and their intervals and shifts,
//! as decimals and as fractions, each reference checked to be a Clock's before the call.

use super::abi::fmi3IntervalQualifier;
use super::Instance;
use crate::Error;

/// The index of Clock among the host's FMI 3.0 types (`TYPE_NAMES`).
pub(super) const CLOCK: usize = 14;

/// What fmi3GetInterval* says of the interval it gives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IntervalQualifier {
    /// fmi3IntervalNotYetKnown: the FMU cannot tell the interval yet.
    NotYetKnown,
    /// fmi3IntervalUnchanged: the interval is the one given before.
    Unchanged,
    /// fmi3IntervalChanged: a new interval.
    Changed,
}

fn qualifiers(
    call: &'static str,
    raw: &[fmi3IntervalQualifier],
) -> Result<Vec<IntervalQualifier>, Error> {
    raw.iter()
        .map(|&q| match q {
            0 => Ok(IntervalQualifier::NotYetKnown),
            1 => Ok(IntervalQualifier::Unchanged),
            2 => Ok(IntervalQualifier::Changed),
            other => Err(Error::broken(
                call,
                format!("the FMU gave the interval qualifier {other}, which the standard does not define (0, 1 or 2)"),
            )),
        })
        .collect()
}

impl Instance<'_> {
    /// That `refs` are Clocks', one value each for `call`.
    fn clocks(&self, call: &'static str, refs: &[u32], values: usize) -> Result<(), Error> {
        self.variables().values(call, refs, CLOCK, values)?;
        Ok(())
    }

    /// fmi3GetClock: whether each clock is active (in Event Mode).
    pub fn get_clock_refs(&self, refs: &[u32]) -> Result<Vec<bool>, Error> {
        self.clocks("fmi3GetClock", refs, refs.len())?;
        let mut out = vec![false; refs.len()];
        // SAFETY: a live instance; both arrays hold `refs.len()` elements.
        self.check("fmi3GetClock", || unsafe {
            (self.api.fmi3GetClock)(
                self.core.component,
                refs.as_ptr(),
                refs.len(),
                out.as_mut_ptr(),
            )
        })?;
        Ok(out)
    }

    /// fmi3SetClock: activates (or not) each input clock (in Event Mode).
    pub fn set_clock_refs(&self, refs: &[u32], active: &[bool]) -> Result<(), Error> {
        self.clocks("fmi3SetClock", refs, active.len())?;
        // SAFETY: a live instance; both arrays hold `refs.len()` elements.
        self.check("fmi3SetClock", || unsafe {
            (self.api.fmi3SetClock)(
                self.core.component,
                refs.as_ptr(),
                refs.len(),
                active.as_ptr(),
            )
        })
    }

    /// fmi3GetIntervalDecimal: each clock's interval in seconds, with its qualifier.
    pub fn get_interval_decimal_refs(
        &self,
        refs: &[u32],
    ) -> Result<Vec<(f64, IntervalQualifier)>, Error> {
        const CALL: &str = "fmi3GetIntervalDecimal";
        self.clocks(CALL, refs, refs.len())?;
        let (mut intervals, mut raw) = (vec![0.0; refs.len()], vec![0; refs.len()]);
        // SAFETY: a live instance; every array holds `refs.len()` elements.
        self.check(CALL, || unsafe {
            (self.api.fmi3GetIntervalDecimal)(
                self.core.component,
                refs.as_ptr(),
                refs.len(),
                intervals.as_mut_ptr(),
                raw.as_mut_ptr(),
            )
        })?;
        Ok(intervals.into_iter().zip(qualifiers(CALL, &raw)?).collect())
    }

    /// fmi3GetIntervalFraction: each clock's interval as counter / resolution seconds, with its
    /// qualifier.
    pub fn get_interval_fraction_refs(
        &self,
        refs: &[u32],
    ) -> Result<Vec<(u64, u64, IntervalQualifier)>, Error> {
        const CALL: &str = "fmi3GetIntervalFraction";
        self.clocks(CALL, refs, refs.len())?;
        let n = refs.len();
        let (mut counters, mut resolutions, mut raw) = (vec![0; n], vec![0; n], vec![0; n]);
        // SAFETY: a live instance; every array holds `refs.len()` elements.
        self.check(CALL, || unsafe {
            (self.api.fmi3GetIntervalFraction)(
                self.core.component,
                refs.as_ptr(),
                n,
                counters.as_mut_ptr(),
                resolutions.as_mut_ptr(),
                raw.as_mut_ptr(),
            )
        })?;
        let q = qualifiers(CALL, &raw)?;
        Ok((0..n)
            .map(|k| (counters[k], resolutions[k], q[k]))
            .collect())
    }

    /// fmi3GetShiftDecimal: each clock's first tick after the start, in seconds.
    pub fn get_shift_decimal_refs(&self, refs: &[u32]) -> Result<Vec<f64>, Error> {
        self.clocks("fmi3GetShiftDecimal", refs, refs.len())?;
        let mut shifts = vec![0.0; refs.len()];
        // SAFETY: a live instance; both arrays hold `refs.len()` elements.
        self.check("fmi3GetShiftDecimal", || unsafe {
            (self.api.fmi3GetShiftDecimal)(
                self.core.component,
                refs.as_ptr(),
                refs.len(),
                shifts.as_mut_ptr(),
            )
        })?;
        Ok(shifts)
    }

    /// fmi3GetShiftFraction: each clock's shift as counter / resolution seconds.
    pub fn get_shift_fraction_refs(&self, refs: &[u32]) -> Result<Vec<(u64, u64)>, Error> {
        self.clocks("fmi3GetShiftFraction", refs, refs.len())?;
        let n = refs.len();
        let (mut counters, mut resolutions) = (vec![0; n], vec![0; n]);
        // SAFETY: a live instance; every array holds `refs.len()` elements.
        self.check("fmi3GetShiftFraction", || unsafe {
            (self.api.fmi3GetShiftFraction)(
                self.core.component,
                refs.as_ptr(),
                n,
                counters.as_mut_ptr(),
                resolutions.as_mut_ptr(),
            )
        })?;
        Ok(counters.into_iter().zip(resolutions).collect())
    }

    /// fmi3SetIntervalDecimal: each clock's interval, in seconds.
    pub fn set_interval_decimal_refs(&self, refs: &[u32], intervals: &[f64]) -> Result<(), Error> {
        self.clocks("fmi3SetIntervalDecimal", refs, intervals.len())?;
        // SAFETY: a live instance; both arrays hold `refs.len()` elements.
        self.check("fmi3SetIntervalDecimal", || unsafe {
            (self.api.fmi3SetIntervalDecimal)(
                self.core.component,
                refs.as_ptr(),
                refs.len(),
                intervals.as_ptr(),
            )
        })
    }

    /// fmi3SetIntervalFraction: each clock's interval as (counter, resolution).
    pub fn set_interval_fraction_refs(
        &self,
        refs: &[u32],
        intervals: &[(u64, u64)],
    ) -> Result<(), Error> {
        self.clocks("fmi3SetIntervalFraction", refs, intervals.len())?;
        let (counters, resolutions): (Vec<u64>, Vec<u64>) = intervals.iter().copied().unzip();
        // SAFETY: a live instance; every array holds `refs.len()` elements.
        self.check("fmi3SetIntervalFraction", || unsafe {
            (self.api.fmi3SetIntervalFraction)(
                self.core.component,
                refs.as_ptr(),
                refs.len(),
                counters.as_ptr(),
                resolutions.as_ptr(),
            )
        })
    }

    /// fmi3SetShiftDecimal: each clock's shift, in seconds.
    pub fn set_shift_decimal_refs(&self, refs: &[u32], shifts: &[f64]) -> Result<(), Error> {
        self.clocks("fmi3SetShiftDecimal", refs, shifts.len())?;
        // SAFETY: a live instance; both arrays hold `refs.len()` elements.
        self.check("fmi3SetShiftDecimal", || unsafe {
            (self.api.fmi3SetShiftDecimal)(
                self.core.component,
                refs.as_ptr(),
                refs.len(),
                shifts.as_ptr(),
            )
        })
    }

    /// fmi3SetShiftFraction: each clock's shift as (counter, resolution).
    pub fn set_shift_fraction_refs(
        &self,
        refs: &[u32],
        shifts: &[(u64, u64)],
    ) -> Result<(), Error> {
        self.clocks("fmi3SetShiftFraction", refs, shifts.len())?;
        let (counters, resolutions): (Vec<u64>, Vec<u64>) = shifts.iter().copied().unzip();
        // SAFETY: a live instance; every array holds `refs.len()` elements.
        self.check("fmi3SetShiftFraction", || unsafe {
            (self.api.fmi3SetShiftFraction)(
                self.core.component,
                refs.as_ptr(),
                refs.len(),
                counters.as_ptr(),
                resolutions.as_ptr(),
            )
        })
    }

    /// Whether the clock called `name` is active.
    pub fn clock(&self, name: &str) -> Result<bool, Error> {
        let vr = self.variables().typed(name, CLOCK)?;
        Ok(self.get_clock_refs(&[vr])?[0])
    }

    /// Activates (or not) the named input clocks.
    pub fn set_clock(&self, values: &[(&str, bool)]) -> Result<(), Error> {
        let (refs, active) = crate::variables::split(&self.variables(), values, CLOCK)?;
        self.set_clock_refs(&refs, &active)
    }

    /// The interval of the clock called `name`, in seconds, with its qualifier.
    pub fn interval_decimal(&self, name: &str) -> Result<(f64, IntervalQualifier), Error> {
        let vr = self.variables().typed(name, CLOCK)?;
        Ok(self.get_interval_decimal_refs(&[vr])?[0])
    }

    /// The shift of the clock called `name`, in seconds.
    pub fn shift_decimal(&self, name: &str) -> Result<f64, Error> {
        let vr = self.variables().typed(name, CLOCK)?;
        Ok(self.get_shift_decimal_refs(&[vr])?[0])
    }
}
