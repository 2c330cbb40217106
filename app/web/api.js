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

const NDJSON = "application/x-ndjson";

// Requests in flight: id -> { label, done, total, cancel }; done/total are the service's
// stages (a streamed request), cancel aborts a request the service stops when it is closed.
const tasks = new Map();
let nextTask = 0;
const busyListeners = [];

// fn(tasks) is called with the requests in flight (empty when idle), each
// { label, done, total, cancel }.
export function onBusy(fn) {
  busyListeners.push(fn);
}

function setBusy(id, task) {
  if (task === null) tasks.delete(id);
  else tasks.set(id, task);
  busyListeners.forEach((fn) => fn([...tasks.values()]));
}

// Cancel every cancellable request in flight (its promise rejects with a Cancelled).
export function cancelAll() {
  tasks.forEach((task) => task.cancel?.());
}

export class Cancelled extends Error {}

// method, path, and a JSON-able body or a FormData; label names the work for the progress
// line. With streamed, the service streams its stages (application/x-ndjson): the line shows
// each as it starts, and the request can be cancelled (cancelAll), which stops the work.
export async function request(method, path, body, label = "Working", { streamed = false } = {}) {
  const id = nextTask++;
  const abort = streamed ? new AbortController() : null;
  const task = { label, done: null, total: null, cancel: abort && (() => abort.abort()) };
  setBusy(id, task);
  try {
    const init = { method, headers: { Accept: streamed ? NDJSON : "application/json" } };
    if (abort) init.signal = abort.signal;
    if (apiKey()) init.headers["X-API-Key"] = apiKey();
    if (body instanceof FormData) {
      init.body = body;
    } else if (body !== undefined) {
      init.body = JSON.stringify(body);
      init.headers["Content-Type"] = "application/json";
    }
    const response = await fetch(path, init);
    const streaming = response.ok && response.headers.get("Content-Type")?.startsWith(NDJSON);
    const data = streaming
      ? await outcome(response, (event) => setBusy(id, { ...task, label:
          `${label}: ${event.stage} (${event.done + 1} of ${event.total})`,
          done: event.done, total: event.total }))
      : response.status === 204 ? null : await response.json().catch(() => null);
    if (!response.ok) throw new ApiError(response.status, data?.detail ?? response.statusText);
    return data;
  } catch (error) {
    if (error?.name === "AbortError") throw new Cancelled(`${label}: cancelled`);
    throw error;
  } finally {
    setBusy(id, null);
  }
}

// The answer of a stream of events: each progress event to onProgress, then the result's body
// (or the error event as an ApiError).
async function outcome(response, onProgress) {
  const reader = response.body.pipeThrough(new TextDecoderStream()).getReader();
  let buffered = "";
  for (;;) {
    const { value, done } = await reader.read();
    if (done) throw new Error("the service ended the stream without an answer");
    buffered += value;
    const lines = buffered.split("\n");
    buffered = lines.pop();
    for (const line of lines.filter(Boolean)) {
      const event = JSON.parse(line);
      if (event.event === "progress") onProgress(event);
      else if (event.event === "error") throw new ApiError(event.status, event.body?.detail);
      else return event.body;
    }
  }
}

export const get = (path, label) => request("GET", path, undefined, label);
export const post = (path, body, label, options) => request("POST", path, body, label, options);
