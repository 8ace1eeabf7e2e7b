// POSTing a JSON body with its upload's progress. fetch says nothing while a body goes out, so a
// body over UPLOAD_PROGRESS_CHARS (a model file's data URIs) goes through XMLHttpRequest, whose
// upload.onprogress does; the answer is a Response either way, so callers read it as fetch's.

export const UPLOAD_PROGRESS_CHARS = 1_000_000;

// onProgress(sent, total, done): bytes of the body sent so far; done once all of it is out.
export function postJson(url, body, { signal, onProgress } = {}) {
  if (!onProgress || body.length <= UPLOAD_PROGRESS_CHARS) {
    return fetch(url, { method: "POST", headers: { "Content-Type": "application/json" }, body, signal });
  }
  return new Promise((resolve, reject) => {
    const xhr = new XMLHttpRequest();
    const abort = () => xhr.abort();
    const total = new Blob([body]).size;
    xhr.open("POST", url);
    xhr.setRequestHeader("Content-Type", "application/json");
    xhr.responseType = "blob";
    xhr.upload.onloadstart = () => onProgress(0, total, false);
    xhr.upload.onprogress = (e) => onProgress(e.loaded, e.lengthComputable ? e.total : total, false);
    xhr.upload.onload = () => onProgress(total, total, true);
    xhr.onload = () => {
      signal?.removeEventListener("abort", abort);
      const empty = [204, 205, 304].includes(xhr.status);
      resolve(new Response(empty ? null : xhr.response, { status: xhr.status, statusText: xhr.statusText, headers: headersOf(xhr) }));
    };
    xhr.onerror = () => { signal?.removeEventListener("abort", abort); reject(new TypeError("the upload failed (network error)")); };
    xhr.onabort = () => reject(new DOMException("The request was aborted.", "AbortError"));
    if (signal?.aborted) { reject(new DOMException("The request was aborted.", "AbortError")); return; }
    signal?.addEventListener("abort", abort, { once: true });
    onProgress(0, total, false);
    xhr.send(body);
  });
}

function headersOf(xhr) {
  const h = new Headers();
  for (const line of xhr.getAllResponseHeaders().trim().split(/\r?\n/)) {
    const at = line.indexOf(":");
    if (at > 0) h.append(line.slice(0, at).trim(), line.slice(at + 1).trim());
  }
  return h;
}

// "3.2 MB": a byte count for the status line; "12 KB" below a megabyte, where "0.0 MB" says nothing.
export const megabytes = (n) => `${(n / 1e6).toFixed(n < 1e7 ? 1 : 0)} MB`;
export const fileSize = (n) => (n < 1e6 ? `${Math.max(1, Math.round(n / 1e3))} KB` : megabytes(n));
