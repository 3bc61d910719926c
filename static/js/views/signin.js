import * as api from "../api.js";
import { h } from "../dom.js";
import { go } from "../app.js";

export function signinView() {
  const input = h("input", { id: "token", name: "token", type: "password", autocomplete: "current-password", required: true, "aria-describedby": "token-help token-error", spellcheck: "false" });
  const error = h("p", { id: "token-error", class: "error", role: "alert" });
  const form = h(
    "form",
    { class: "panel narrow", novalidate: true },
    h("h1", {}, "Sign in to Motus"),
    h("div", { class: "field" }, h("label", { for: "token" }, "Access token"), input,
      h("p", { id: "token-help", class: "hint" }, "Paste the token your administrator gave you (created with ", h("code", {}, "motus token create"), "). It is kept only in this browser tab.")),
    error,
    h("div", { class: "actions" }, h("button", { type: "submit", class: "primary" }, "Sign in")),
  );
  form.addEventListener("submit", async (ev) => {
    ev.preventDefault();
    error.textContent = "";
    const t = input.value.trim();
    if (!t) {
      error.textContent = "Enter your access token.";
      input.focus();
      return;
    }
    api.setToken(t);
    try {
      await api.get("/api/v1/session");
      go("#/patients");
    } catch (e) {
      api.setToken(null);
      error.textContent = e.status === 401 ? "This token is not valid. Check it and try again." : e.message;
      input.focus();
    }
  });
  setTimeout(() => input.focus(), 0);
  return form;
}
