// Numbers as the page writes them.

// A cost J (dimensionless, >= 0): two decimals, or three significant digits when small.
export function formatCost(J) {
  return J >= 0.01 || J === 0 ? J.toFixed(2) : J.toExponential(2);
}

// A p-value: two significant digits, or an exponent when tiny.
export function formatP(p) {
  return p < 1e-4 ? p.toExponential(1) : p.toPrecision(2);
}
