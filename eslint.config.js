// eslint (flat config) over the project's JavaScript: the viewer (web/), the module's
// wrapper (wasm/*.mjs), the servers and the tests. `npm run lint`; .ci/lint runs it.
// The recommended rules, and no function longer than 120 lines.
import js from '@eslint/js';
import globals from 'globals';

export default [
  { ignores: ['wasm/dist/', 'build*/', 'node_modules/', 'site/'] },
  js.configs.recommended,
  {
    languageOptions: { ecmaVersion: 2024, sourceType: 'module' },
    rules: { 'max-lines-per-function': ['error', { max: 120 }] },
  },
  { files: ['web/**/*.js'], languageOptions: { globals: globals.browser } },
  // The worker's functions, run as a classic worker script (Draco's decoder is one).
  { files: ['web/patchwave-worker.js'], languageOptions: { globals: globals.worker } },
  // The module's wrapper runs in browsers, workers and Node.
  { files: ['wasm/*.mjs'], languageOptions: { globals: { ...globals.browser, ...globals.node } } },
  { files: ['server/**', 'tests/**', 'web/docs/**', 'eslint.config.js'], languageOptions: { globals: globals.node } },
  // Browser tests hand functions to the page (page.evaluate), which run there.
  { files: ['tests/e2e/**', 'web/docs/**'], languageOptions: { globals: { ...globals.node, ...globals.browser } } },
];
