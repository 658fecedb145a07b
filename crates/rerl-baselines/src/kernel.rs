//! The fused LSTM: forward pass and back-propagation through time over plain `f32` slices.
//!
//! One direction of a one-layer LSTM with one-hot inputs, PyTorch's equations and gate order
//! (`i, f, g, o`):
//!
//! ```text
//! z_t = W_ih x_t + b_ih + W_hh h_{t-1} + b_hh        (x_t one-hot: a column of W_ih)
//! i, f, o = sigmoid(z_i, z_f, z_o);  g = tanh(z_g)
//! c_t = f * c_{t-1} + i * g;         h_t = o * tanh(c_t)
//! ```
//!
//! The hidden size is tiny (8), so the matrices are a few hundred numbers: straight loops over
//! contiguous buffers beat any general matrix routine. Sequences are processed one after the
//! other through a [`Cache`] sized for the longest one; gradients accumulate over the whole batch.
//! Nothing here allocates.

/// Borrowed weights of one LSTM direction, PyTorch layout (`w_ih: 4H x V`, `w_hh: 4H x H`).
pub(crate) struct LstmWeights<'a> {
    pub w_ih: &'a [f32],
    pub w_hh: &'a [f32],
    pub b_ih: &'a [f32],
    pub b_hh: &'a [f32],
}

/// Gradient accumulators of one LSTM direction, same layout. `b` is the gradient of both
/// biases (they receive the same one).
pub(crate) struct LstmGrads<'a> {
    pub w_ih: &'a mut [f32],
    pub w_hh: &'a mut [f32],
    pub b: &'a mut [f32],
}

/// Activations of one sequence, kept for the backward pass.
pub(crate) struct Cache {
    hidden: usize,
    /// Post-activation gates `i, f, g, o`, `4H` per step.
    gates: Vec<f32>,
    /// Cell states, `H` per step, with `c_{-1} = 0` in front: step `t` is at `(t + 1) * H`.
    c: Vec<f32>,
    /// `tanh(c_t)`, `H` per step.
    tanh_c: Vec<f32>,
    /// Hidden states with `h_{-1} = 0` in front, like `c`.
    h: Vec<f32>,
    /// Summed biases `b_ih + b_hh`.
    bias: Vec<f32>,
    /// Backward scratch: gate pre-activation gradients, recurrent `dh` and `dc`.
    dz: Vec<f32>,
    dh: Vec<f32>,
    dc: Vec<f32>,
}

impl Cache {
    pub(crate) fn new(hidden: usize, max_steps: usize) -> Self {
        Cache {
            hidden,
            gates: vec![0.0; 4 * hidden * max_steps],
            c: vec![0.0; hidden * (max_steps + 1)],
            tanh_c: vec![0.0; hidden * max_steps],
            h: vec![0.0; hidden * (max_steps + 1)],
            bias: vec![0.0; 4 * hidden],
            dz: vec![0.0; 4 * hidden],
            dh: vec![0.0; hidden],
            dc: vec![0.0; hidden],
        }
    }

    /// The hidden state after step `t`.
    pub(crate) fn h(&self, t: usize) -> &[f32] {
        &self.h[(t + 1) * self.hidden..(t + 2) * self.hidden]
    }

    /// The hidden state after the last of `steps` steps (zero for an empty sequence).
    pub(crate) fn h_final(&self, steps: usize) -> &[f32] {
        &self.h[steps * self.hidden..(steps + 1) * self.hidden]
    }

    /// Sums the biases once per batch (they are constant during it).
    pub(crate) fn set_bias(&mut self, w: &LstmWeights<'_>) {
        for ((b, x), y) in self.bias.iter_mut().zip(w.b_ih).zip(w.b_hh) {
            *b = x + y;
        }
    }
}

#[inline]
fn sigmoid(x: f32) -> f32 {
    1.0 / (1.0 + (-x).exp())
}

/// Runs one direction over `tokens` (indices of one-hot inputs among `input` columns). Call
/// [`Cache::set_bias`] with the same weights first.
pub(crate) fn forward(w: &LstmWeights<'_>, input: usize, tokens: &[u32], cache: &mut Cache) {
    let hs = cache.hidden;
    let g4 = 4 * hs;
    for (t, &tok) in tokens.iter().enumerate() {
        let tok = tok as usize;
        let z = &mut cache.gates[t * g4..(t + 1) * g4];
        let h_prev = &cache.h[t * hs..(t + 1) * hs];
        for (r, zr) in z.iter_mut().enumerate() {
            let row = &w.w_hh[r * hs..(r + 1) * hs];
            let mut s = cache.bias[r] + w.w_ih[r * input + tok];
            for (a, b) in row.iter().zip(h_prev) {
                s += a * b;
            }
            *zr = s;
        }
        let (c_head, c_tail) = cache.c.split_at_mut((t + 1) * hs);
        let c_prev = &c_head[t * hs..];
        let c_now = &mut c_tail[..hs];
        let tc = &mut cache.tanh_c[t * hs..(t + 1) * hs];
        let h_now = &mut cache.h[(t + 1) * hs..(t + 2) * hs];
        for k in 0..hs {
            let i = sigmoid(z[k]);
            let f = sigmoid(z[hs + k]);
            let g = z[2 * hs + k].tanh();
            let o = sigmoid(z[3 * hs + k]);
            z[k] = i;
            z[hs + k] = f;
            z[2 * hs + k] = g;
            z[3 * hs + k] = o;
            let c = f * c_prev[k] + i * g;
            c_now[k] = c;
            let th = c.tanh();
            tc[k] = th;
            h_now[k] = o * th;
        }
    }
}

/// Back-propagates through the `tokens.len()` steps last run by [`forward`] on this cache.
/// `dh_out` holds the loss gradient with respect to each `h_t` (`H` per step); gradients are
/// added to `g`.
pub(crate) fn backward(
    w: &LstmWeights<'_>,
    input: usize,
    tokens: &[u32],
    dh_out: &[f32],
    cache: &mut Cache,
    g: &mut LstmGrads<'_>,
) {
    let hs = cache.hidden;
    let g4 = 4 * hs;
    cache.dh.fill(0.0);
    cache.dc.fill(0.0);
    for t in (0..tokens.len()).rev() {
        let gates = &cache.gates[t * g4..(t + 1) * g4];
        let c_prev = &cache.c[t * hs..(t + 1) * hs];
        let tc = &cache.tanh_c[t * hs..(t + 1) * hs];
        let dh_t = &dh_out[t * hs..(t + 1) * hs];
        for k in 0..hs {
            let i = gates[k];
            let f = gates[hs + k];
            let gg = gates[2 * hs + k];
            let o = gates[3 * hs + k];
            let dh = dh_t[k] + cache.dh[k];
            let d_o = dh * tc[k];
            let dc = cache.dc[k] + dh * o * (1.0 - tc[k] * tc[k]);
            cache.dz[k] = dc * gg * i * (1.0 - i);
            cache.dz[hs + k] = dc * c_prev[k] * f * (1.0 - f);
            cache.dz[2 * hs + k] = dc * i * (1.0 - gg * gg);
            cache.dz[3 * hs + k] = d_o * o * (1.0 - o);
            cache.dc[k] = dc * f;
        }
        let tok = tokens[t] as usize;
        let h_prev = &cache.h[t * hs..(t + 1) * hs];
        cache.dh.fill(0.0);
        for r in 0..g4 {
            let dz = cache.dz[r];
            g.b[r] += dz;
            g.w_ih[r * input + tok] += dz;
            let w_row = &w.w_hh[r * hs..(r + 1) * hs];
            let g_row = &mut g.w_hh[r * hs..(r + 1) * hs];
            for k in 0..hs {
                g_row[k] += dz * h_prev[k];
                cache.dh[k] += dz * w_row[k];
            }
        }
    }
}

/// Splits `buf` into consecutive mutable pieces of the given sizes.
pub(crate) fn split_mut<const N: usize>(mut buf: &mut [f32], sizes: [usize; N]) -> [&mut [f32]; N] {
    sizes.map(|n| {
        let (head, tail) = std::mem::take(&mut buf).split_at_mut(n);
        buf = tail;
        head
    })
}

/// Splits `buf` into consecutive pieces of the given sizes.
pub(crate) fn split<const N: usize>(mut buf: &[f32], sizes: [usize; N]) -> [&[f32]; N] {
    sizes.map(|n| {
        let (head, tail) = buf.split_at(n);
        buf = tail;
        head
    })
}

/// `out = log_softmax(logits)`; returns nothing, writes in place.
pub(crate) fn log_softmax(logits: &mut [f32]) {
    let max = logits.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    let mut sum = 0.0;
    for l in logits.iter() {
        sum += (l - max).exp();
    }
    let lse = max + sum.ln();
    for l in logits.iter_mut() {
        *l -= lse;
    }
}
