//! A minimal complex number, enough for the Airy functions of [`super::airy`].

use std::ops::{Add, Div, Mul, Neg, Sub};

/// `re + i im`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct C {
    pub re: f64,
    pub im: f64,
}

impl C {
    pub const ZERO: C = C { re: 0.0, im: 0.0 };
    pub const ONE: C = C { re: 1.0, im: 0.0 };

    #[inline]
    pub const fn new(re: f64, im: f64) -> C {
        C { re, im }
    }

    #[inline]
    pub fn real(re: f64) -> C {
        C { re, im: 0.0 }
    }

    /// `r e^{i theta}`.
    #[inline]
    pub fn polar(r: f64, theta: f64) -> C {
        C::new(r * theta.cos(), r * theta.sin())
    }

    #[inline]
    pub fn abs(self) -> f64 {
        self.re.hypot(self.im)
    }

    /// Principal argument in `(-pi, pi]`.
    #[inline]
    pub fn arg(self) -> f64 {
        self.im.atan2(self.re)
    }

    #[inline]
    pub fn exp(self) -> C {
        C::polar(self.re.exp(), self.im)
    }

    /// Principal logarithm.
    #[inline]
    pub fn ln(self) -> C {
        C::new(self.abs().ln(), self.arg())
    }

    /// Principal power `z^p = exp(p ln z)` for real `p`.
    #[inline]
    pub fn powf(self, p: f64) -> C {
        C::polar(self.abs().powf(p), p * self.arg())
    }

    #[inline]
    pub fn scale(self, s: f64) -> C {
        C::new(self.re * s, self.im * s)
    }
}

impl Add for C {
    type Output = C;
    #[inline]
    fn add(self, o: C) -> C {
        C::new(self.re + o.re, self.im + o.im)
    }
}

impl Sub for C {
    type Output = C;
    #[inline]
    fn sub(self, o: C) -> C {
        C::new(self.re - o.re, self.im - o.im)
    }
}

impl Mul for C {
    type Output = C;
    #[inline]
    fn mul(self, o: C) -> C {
        C::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
}

impl Div for C {
    type Output = C;
    #[inline]
    fn div(self, o: C) -> C {
        // Smith's algorithm, safe against overflow for large |o|.
        if o.re.abs() >= o.im.abs() {
            let r = o.im / o.re;
            let d = o.re + o.im * r;
            C::new((self.re + self.im * r) / d, (self.im - self.re * r) / d)
        } else {
            let r = o.re / o.im;
            let d = o.re * r + o.im;
            C::new((self.re * r + self.im) / d, (self.im * r - self.re) / d)
        }
    }
}

impl Neg for C {
    type Output = C;
    #[inline]
    fn neg(self) -> C {
        C::new(-self.re, -self.im)
    }
}

impl Mul<f64> for C {
    type Output = C;
    #[inline]
    fn mul(self, s: f64) -> C {
        self.scale(s)
    }
}

impl Add<f64> for C {
    type Output = C;
    #[inline]
    fn add(self, s: f64) -> C {
        C::new(self.re + s, self.im)
    }
}
