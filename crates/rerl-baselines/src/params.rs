//! Flat parameter buffers, their names and shapes, and their mirror in a candle `VarMap`.
//!
//! Training runs on one contiguous `Vec<f32>` (fast, no allocation per iteration); the
//! [`VarMap`] holds the same values under PyTorch's names so that candle can save, load and
//! check them. [`Layout`] is the bridge: segment `k` of the flat buffer is the tensor named
//! `segments[k].name`, row-major in `segments[k].shape`.

use candle_core::{DType, Device, Tensor, Var};
use candle_nn::VarMap;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use crate::BaselineError;

/// One named tensor inside a flat parameter buffer.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// The tensor's name in the `VarMap` (PyTorch's naming: `lstm.weight_ih_l0`, ...).
    pub name: String,
    /// Its shape (row-major).
    pub shape: Vec<usize>,
    /// Where it starts in the flat buffer.
    pub offset: usize,
    /// PyTorch's default initialisation draws it from `U(-bound, bound)`.
    pub bound: f32,
}

impl Segment {
    /// Number of scalars.
    pub fn len(&self) -> usize {
        self.shape.iter().product()
    }

    /// True for a tensor without elements.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The segment's range in the flat buffer.
    pub fn range(&self) -> std::ops::Range<usize> {
        self.offset..self.offset + self.len()
    }
}

/// The named segments of a flat parameter buffer, in storage order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Layout {
    segments: Vec<Segment>,
    total: usize,
}

impl Layout {
    /// Appends a tensor; returns its offset.
    pub(crate) fn push(&mut self, name: impl Into<String>, shape: &[usize], bound: f32) -> usize {
        let offset = self.total;
        let segment = Segment {
            name: name.into(),
            shape: shape.to_vec(),
            offset,
            bound,
        };
        self.total += segment.len();
        self.segments.push(segment);
        offset
    }

    /// Appends the four tensors of one LSTM direction (PyTorch names, gate order i, f, g, o).
    pub(crate) fn push_lstm(&mut self, prefix: &str, suffix: &str, input: usize, hidden: usize) {
        let bound = 1.0 / (hidden as f32).sqrt();
        let g4 = 4 * hidden;
        self.push(format!("{prefix}.weight_ih_l0{suffix}"), &[g4, input], bound);
        self.push(format!("{prefix}.weight_hh_l0{suffix}"), &[g4, hidden], bound);
        self.push(format!("{prefix}.bias_ih_l0{suffix}"), &[g4], bound);
        self.push(format!("{prefix}.bias_hh_l0{suffix}"), &[g4], bound);
    }

    /// Appends a linear layer `out x input` with its bias (PyTorch's `nn.Linear` init bound).
    pub(crate) fn push_linear(&mut self, prefix: &str, input: usize, out: usize) {
        let bound = 1.0 / (input as f32).sqrt();
        self.push(format!("{prefix}.weight"), &[out, input], bound);
        self.push(format!("{prefix}.bias"), &[out], bound);
    }

    /// The segments, in storage order.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// Total number of scalars.
    pub fn total(&self) -> usize {
        self.total
    }

    /// The segment called `name`.
    pub fn segment(&self, name: &str) -> Option<&Segment> {
        self.segments.iter().find(|s| s.name == name)
    }

    /// PyTorch's default initialisation, every segment from `U(-bound, bound)`, drawn in storage
    /// order from `rng`.
    pub(crate) fn init(&self, rng: &mut ChaCha8Rng) -> Vec<f32> {
        let mut values = Vec::with_capacity(self.total);
        for s in &self.segments {
            for _ in 0..s.len() {
                values.push(rng.random_range(-s.bound..s.bound));
            }
        }
        values
    }

    /// A fresh `VarMap` holding `values` (f32, CPU), one variable per segment.
    pub fn to_varmap(&self, values: &[f32], model: &str) -> Result<VarMap, BaselineError> {
        let varmap = VarMap::new();
        {
            let mut data = varmap.data().lock().map_err(|_| poisoned(model))?;
            for s in &self.segments {
                let t = Tensor::from_slice(&values[s.range()], s.shape.as_slice(), &Device::Cpu)
                    .map_err(BaselineError::candle(model))?;
                let var = Var::from_tensor(&t).map_err(BaselineError::candle(model))?;
                data.insert(s.name.clone(), var);
            }
        }
        Ok(varmap)
    }

    /// Writes `values` into the existing variables of `varmap`.
    pub(crate) fn store(&self, values: &[f32], varmap: &VarMap, model: &str) -> Result<(), BaselineError> {
        let data = varmap.data().lock().map_err(|_| poisoned(model))?;
        for s in &self.segments {
            let var = data.get(&s.name).ok_or_else(|| missing(model, s))?;
            let t = Tensor::from_slice(&values[s.range()], s.shape.as_slice(), &Device::Cpu)
                .map_err(BaselineError::candle(model))?;
            var.set(&t).map_err(BaselineError::candle(model))?;
        }
        Ok(())
    }

    /// Reads every segment from `varmap` into a flat buffer, checking names and shapes.
    pub fn load(&self, varmap: &VarMap, model: &str) -> Result<Vec<f32>, BaselineError> {
        let data = varmap.data().lock().map_err(|_| poisoned(model))?;
        let mut values = Vec::with_capacity(self.total);
        for s in &self.segments {
            let var = data.get(&s.name).ok_or_else(|| missing(model, s))?;
            let found = var.as_tensor().dims().to_vec();
            if found != s.shape {
                return Err(BaselineError::ParameterShape {
                    model: model.to_string(),
                    name: s.name.clone(),
                    expected: s.shape.clone(),
                    found,
                });
            }
            let flat = var
                .as_tensor()
                .to_dtype(DType::F32)
                .and_then(|t| t.flatten_all())
                .and_then(|t| t.to_vec1::<f32>())
                .map_err(BaselineError::candle(model))?;
            values.extend_from_slice(&flat);
        }
        Ok(values)
    }

    /// Reads the tensors of a safetensors file into a flat buffer, checking names and shapes.
    pub(crate) fn load_file(&self, path: &std::path::Path, model: &str) -> Result<Vec<f32>, BaselineError> {
        let zeros = vec![0.0; self.total];
        let mut varmap = self.to_varmap(&zeros, model)?;
        // `VarMap::load` only checks element counts indirectly; check shapes before setting.
        let tensors =
            candle_core::safetensors::load(path, &Device::Cpu).map_err(BaselineError::candle(model))?;
        for s in &self.segments {
            let t = tensors.get(&s.name).ok_or_else(|| missing(model, s))?;
            if t.dims() != s.shape.as_slice() {
                return Err(BaselineError::ParameterShape {
                    model: model.to_string(),
                    name: s.name.clone(),
                    expected: s.shape.clone(),
                    found: t.dims().to_vec(),
                });
            }
        }
        varmap.load(path).map_err(BaselineError::candle(model))?;
        self.load(&varmap, model)
    }
}

fn missing(model: &str, s: &Segment) -> BaselineError {
    BaselineError::ParameterShape {
        model: model.to_string(),
        name: s.name.clone(),
        expected: s.shape.clone(),
        found: Vec::new(),
    }
}

fn poisoned(model: &str) -> BaselineError {
    BaselineError::Config {
        model: model.to_string(),
        reason: "the VarMap's lock was poisoned by a panic elsewhere".to_string(),
    }
}

/// Stochastic gradient descent with momentum, PyTorch's semantics (`torch.optim.SGD` with
/// `dampening = 0`, no Nesterov, no weight decay): `v = momentum * v + g; p -= lr * v`, the buffer
/// starting at zero so that the first step is `v = g`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MomentumSgdConfig {
    /// The learning rate.
    pub learning_rate: f64,
    /// The momentum factor.
    pub momentum: f64,
}

impl MomentumSgdConfig {
    /// One update of `params` by `grads`, `velocity` carrying the momentum buffer.
    pub(crate) fn step(&self, params: &mut [f32], velocity: &mut [f32], grads: &[f32]) {
        let lr = self.learning_rate as f32;
        let mu = self.momentum as f32;
        for ((p, v), g) in params.iter_mut().zip(velocity.iter_mut()).zip(grads) {
            *v = mu * *v + g;
            *p -= lr * *v;
        }
    }
}
