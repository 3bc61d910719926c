// Showing the API's validation errors beside the field they name.

/**
 * Puts the error `e` (ApiError with `field`, a JSON path) next to the input whose
 * `data-path` is the longest prefix of the field, marks the input invalid and focuses it.
 * `strip` is removed from the front of the field first (e.g. "data."). Returns false when no
 * input matches (the caller shows the message elsewhere).
 */
export function showFieldError(form, e, strip = "") {
  if (!e || !e.field) return false;
  let field = e.field;
  if (strip && field.startsWith(strip)) field = field.slice(strip.length);
  let best = null;
  for (const input of form.querySelectorAll("[data-path]")) {
    const p = input.dataset.path;
    if ((field === p || field.startsWith(p + ".") || field.startsWith(p + "[")) && (!best || p.length > best.dataset.path.length)) {
      if (input.offsetParent !== null || input.type === "hidden") best = input;
      else if (!best) best = input;
    }
  }
  if (!best) return false;
  const err = document.getElementById(best.id + "-error");
  if (err) err.textContent = e.message;
  best.setAttribute("aria-invalid", "true");
  const details = best.closest("details");
  if (details) details.open = true;
  best.focus();
  best.scrollIntoView({ block: "center" });
  return true;
}

export function clearErrors(form) {
  for (const el of form.querySelectorAll("[aria-invalid]")) el.removeAttribute("aria-invalid");
  for (const el of form.querySelectorAll(".error")) el.textContent = "";
}
