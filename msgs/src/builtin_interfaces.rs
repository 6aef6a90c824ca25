//! `builtin_interfaces`: Time and Duration.

ros_message! {
    /// `builtin_interfaces/Time`: seconds and nanoseconds since the epoch (or sim start).
    "builtin_interfaces" / "Time" => pub struct Time {
        pub sec: i32,
        pub nanosec: u32,
    }
}

ros_message! {
    /// `builtin_interfaces/Duration`.
    "builtin_interfaces" / "Duration" => pub struct Duration {
        pub sec: i32,
        pub nanosec: u32,
    }
}

impl Time {
    /// From seconds as f64 (negative times clamp to zero: ROS times are non-negative).
    pub fn from_secs_f64(t: f64) -> Time {
        if !t.is_finite() || t <= 0.0 {
            return Time::default();
        }
        let sec = t.floor();
        let mut nanosec = ((t - sec) * 1e9).round() as u32;
        let mut sec = sec as i64;
        if nanosec >= 1_000_000_000 {
            nanosec -= 1_000_000_000;
            sec += 1;
        }
        Time {
            sec: sec.min(i32::MAX as i64) as i32,
            nanosec,
        }
    }
    /// From nanoseconds.
    pub fn from_nanos(ns: i64) -> Time {
        let ns = ns.max(0);
        Time {
            sec: (ns / 1_000_000_000).min(i32::MAX as i64) as i32,
            nanosec: (ns % 1_000_000_000) as u32,
        }
    }
    /// As seconds.
    pub fn as_secs_f64(&self) -> f64 {
        self.sec as f64 + self.nanosec as f64 * 1e-9
    }
    /// As nanoseconds.
    pub fn as_nanos(&self) -> i64 {
        self.sec as i64 * 1_000_000_000 + self.nanosec as i64
    }
}

impl Duration {
    /// From seconds as f64 (`nanosec` is always in [0, 1e9), as ROS requires).
    pub fn from_secs_f64(t: f64) -> Duration {
        let sec = t.floor();
        let nanosec = (((t - sec) * 1e9).round() as u32).min(999_999_999);
        Duration {
            sec: sec as i32,
            nanosec,
        }
    }
    /// As seconds.
    pub fn as_secs_f64(&self) -> f64 {
        self.sec as f64 + self.nanosec as f64 * 1e-9
    }
}

impl From<ros2_client::ROSTime> for Time {
    fn from(t: ros2_client::ROSTime) -> Time {
        Time::from_nanos(t.to_nanos())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seconds_round_trip() {
        let t = Time::from_secs_f64(12.25);
        assert_eq!(
            t,
            Time {
                sec: 12,
                nanosec: 250_000_000
            }
        );
        assert_eq!(t.as_secs_f64(), 12.25);
        assert_eq!(Time::from_secs_f64(-1.0), Time::default());
        assert_eq!(Time::from_secs_f64(f64::NAN), Time::default());
        assert_eq!(Time::from_nanos(1_500_000_000).as_nanos(), 1_500_000_000);
        let d = Duration::from_secs_f64(-0.25);
        assert_eq!(
            d,
            Duration {
                sec: -1,
                nanosec: 750_000_000
            }
        );
        assert_eq!(d.as_secs_f64(), -0.25);
    }
}
