// The dashboard's one door to the service: JSON over fetch, with FastAPI's error detail made
// readable, and a count of requests in flight so the page can show that it is working.

export class ApiError extends Error {
  constructor(status, detail) {
    super(describeDetail(detail));
    this.status = status;
    this.detail = detail;
  }
}

// FastAPI's 422 detail is a list of {loc, msg}; other errors carry a string.
export function describeDetail(detail) {
  if (Array.isArray(detail)) {
    return detail
      .map((item) => {
        const where = (item.loc ?? []).filter((part) => part !== "body").join(".");
        return where ? `${where}: ${item.msg}` : item.msg;
      })
      .join("\n");
  }
  return typeof detail === "string" ? detail : JSON.stringify(detail);
}

// The API key, when the service requires one (API_KEYS): kept for this browser tab only and
// sent as X-API-Key with every request.
const KEY_STORAGE = "lateral-dynamics-api-key";

export function setApiKey(key) {
  if (key) sessionStorage.setItem(KEY_STORAGE, key);
  else sessionStorage.removeItem(KEY_STORAGE);
}

export const apiKey = () => sessionStorage.getItem(KEY_STORAGE) ?? "";

const tasks = new Map();
let nextTask = 0;
const busyListeners = [];

// fn(labels) is called with the labels of the requests in flight (empty when idle).
export function onBusy(fn) {
  busyListeners.push(fn);
}

function setBusy(id, label) {
  if (label === null) tasks.delete(id);
  else tasks.set(id, label);
  busyListeners.forEach((fn) => fn([...tasks.values()]));
}

// method, path, and a JSON-able body or a FormData; label names the work for the progress line.
export async function request(method, path, body, label = "Working") {
  const id = nextTask++;
  setBusy(id, label);
  try {
    const init = { method, headers: { Accept: "application/json" } };
    if (apiKey()) init.headers["X-API-Key"] = apiKey();
    if (body instanceof FormData) {
      init.body = body;
    } else if (body !== undefined) {
      init.body = JSON.stringify(body);
      init.headers["Content-Type"] = "application/json";
    }
    const response = await fetch(path, init);
    const data = response.status === 204 ? null : await response.json().catch(() => null);
    if (!response.ok) throw new ApiError(response.status, data?.detail ?? response.statusText);
    return data;
  } finally {
    setBusy(id, null);
  }
}

export const get = (path, label) => request("GET", path, undefined, label);
export const post = (path, body, label) => request("POST", path, body, label);
